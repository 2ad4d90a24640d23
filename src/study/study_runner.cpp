// SPDX-License-Identifier: GPL-3.0-or-later
#include "study/study_runner.hpp"

#include <sys/resource.h>

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>

#include "evolve/run_folder.hpp"
#include "hormodular/files.hpp"
#include "hormodular/gait/gait_model.hpp"
#include "hormodular/gait/genotype.hpp"
#include "hormodular/hormones/keyed_gait.hpp"
#include "hormodular/topology/robot_description.hpp"
#include "study/study_database.hpp"

namespace hormodular::study {

namespace fs = std::filesystem;

namespace {

double processCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

// Why `study` is not the study a database recorded (`recorded`, its fingerprint): an Error naming the
// input file that changed, or the study file and the first key that differs; none when it is the same.
std::optional<Error> studyDifference(const std::string& recorded, const StudyDefinition& study,
                                     const fs::path& databaseFile) {
  nlohmann::json was, now = nlohmann::json::parse(study.fingerprint());
  try {
    was = nlohmann::json::parse(recorded);
  } catch (const std::exception&) {
    return Error({databaseFile.string(), 0}, "its study definition cannot be read");
  }
  if (!was.contains("inputs")) now.erase("inputs");  // a round-3 study recorded its robots' content only
  if (was == now) return std::nullopt;
  auto changed = [&](const fs::path& file, const std::string& key) {
    return Error({file.string(), 0}, "(" + key + " of " + study.file.string() +
                                         ") changed since the study began: its content is not what " +
                                         databaseFile.string() +
                                         " recorded, and --resume would run the rest of the study on other "
                                         "inputs; restore it, or start a new study in a new folder");
  };
  if (was.contains("inputs") && was["inputs"].is_array())
    for (const auto& input : study.inputs)
      for (const auto& w : was["inputs"])
        if (w.is_object() && w.value("key", "") == input.key && w.value("file", "") == input.given &&
            w.value("content_fnv1a", "") != input.contentHash)
          return changed(input.file, input.key);
  if (was.contains("robots") && was["robots"].is_array() && was["robots"].size() == study.robots.size())
    for (std::size_t i = 0; i < study.robots.size(); ++i) {
      const auto& w = was["robots"][i];
      if (w.is_object() && w.value("file", "") == study.robots[i].given &&
          w.value("content_fnv1a", "") != now["robots"][i]["content_fnv1a"])
        return changed(study.robots[i].file, "robots[" + std::to_string(i) + "]");
    }
  std::string key = "definition";
  for (const auto& [k, value] : was.items())
    if (!now.contains(k) || now[k] != value) {
      key = k;
      break;
    }
  if (key == "definition")
    for (const auto& [k, value] : now.items())
      if (!was.contains(k)) {
        key = k;
        break;
      }
  return Error({databaseFile.string(), 0}, "holds another study than " + study.file.string() + " (its \"" + key +
                                               "\" differs); --resume continues the study it was made from");
}

// Whether `file` is a database a kill left before its schema was committed: no table, no version.
bool isUnmadeDatabase(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return false;  // refused where it is opened; SQLite would block on a FIFO
  try {
    Database db(file, Database::Mode::ReadWrite);
    Statement tables = db.prepare("SELECT count(*) FROM sqlite_master");
    Statement version = db.prepare("PRAGMA user_version");
    return tables.step() && tables.integer(0) == 0 && version.step() && version.integer(0) == 0;
  } catch (const Error&) {
    return false;  // not a database at all: refused as such where it is opened
  }
}

class StudyRunner {
 public:
  StudyRunner(const StudyDefinition& study, fs::path folder, const std::function<pagmo::bfe(std::size_t)>& evaluatorFor,
              const StudyRunOptions& options)
      : study_(study), folder_(std::move(folder)), evaluatorFor_(evaluatorFor), options_(options) {}

  void run() {
    openStudyFolder();
    if (options_.started) options_.started();
    runs_ = database_->runs();
    for (const auto& c : study_.cells) runsLeft_[c.name] = 0;
    for (const auto& r : runs_) {
      if (r.status == "done")
        ++runsDone_;
      else
        ++runsLeft_[r.cell];
    }
    for (const auto& [cell, left] : runsLeft_) cellsDone_ += left == 0;
    for (std::size_t i = 0; i < runs_.size(); ++i) {
      if (runs_[i].status == "done") continue;
      runOne(runs_[i], evaluatorFor_(i));
      ++runsDone_;
      if (--runsLeft_[runs_[i].cell] == 0) ++cellsDone_;
    }
  }

 private:
  void openStudyFolder() {
    std::error_code ec;
    const fs::path databaseFile = folder_ / kDatabaseFile;
    if (options_.resume) {
      if (!fs::is_directory(folder_)) throw Error({folder_.string(), 0}, "no study folder to resume");
      lock_ = std::make_unique<FolderLock>(folder_);
      try {
        if (fs::exists(databaseFile) && !isUnmadeDatabase(databaseFile)) {
          database_.emplace(StudyDatabase::open(databaseFile, true));
          if (auto refusal = studyDifference(database_->fingerprint(), study_, databaseFile)) throw *refusal;
          writeStudyCopy();  // a study killed before it was written
          return;
        }
        // Killed before its database was made, or while it was being made: it starts now.
        for (const auto& entry : fs::directory_iterator(folder_)) {
          const std::string name = entry.path().filename().string();
          const std::string database = kDatabaseFile;
          if (name != FolderLock::kFileName && name != database && name != database + "-wal" &&
              name != database + "-shm" && name != database + "-journal")
            throw Error({folder_.string(), 0}, "holds no study (no study.sqlite): start it without --resume");
        }
        for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(databaseFile.string() + suffix);
        database_.emplace(StudyDatabase::create(databaseFile, study_));
      } catch (...) {
        database_.reset();
        lock_->removeIfCreated();
        throw;
      }
      if (options_.note) options_.note("starting the study: it was stopped before its database was made");
      writeStudyCopy();
      return;
    }
    if (fs::exists(fs::symlink_status(folder_, ec)) && !fs::is_directory(folder_, ec))
      throw Error({folder_.string(), 0}, "exists and is not a folder");
    const std::vector<fs::path> made = missingFolders(folder_);
    fs::create_directories(folder_, ec);
    if (ec) throw Error({folder_.string(), 0}, "cannot make the study folder: " + ec.message());
    bool madeDatabase = false;
    try {
      lock_ = std::make_unique<FolderLock>(folder_);
      if (fs::exists(databaseFile))
        throw Error({folder_.string(), 0}, "already holds a study: continue it with --resume, or give a new folder");
      for (const auto& entry : fs::directory_iterator(folder_))
        if (entry.path().filename() != FolderLock::kFileName)
          throw Error({folder_.string(), 0}, "is not empty and holds no study (" + entry.path().filename().string() +
                                                 "); a new study needs a new or empty folder");
      madeDatabase = true;
      database_.emplace(StudyDatabase::create(databaseFile, study_));
    } catch (...) {
      database_.reset();
      if (madeDatabase)  // only the database this call began to make, never one that was there
        for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(databaseFile.string() + suffix, ec);
      if (lock_) lock_->removeIfCreated();
      for (const auto& f : made) fs::remove(f, ec);
      throw;
    }
    writeStudyCopy();
  }

  // study.json, the study file as it was given, unless a resumed study has it already.
  void writeStudyCopy() {
    removeStaleTemporaries(folder_, {"study.json"});
    if (!fs::exists(folder_ / "study.json")) writeFileAtomically(folder_ / "study.json", readTextFile(study_.file));
  }

  const StudyCell& cellNamed(const std::string& name) const {
    for (const auto& c : study_.cells)
      if (c.name == name) return c;
    throw Error("the study has no cell " + name);
  }

  void runOne(const RunRow& row, const pagmo::bfe& evaluator) {
    const StudyCell& cell = cellNamed(row.cell);
    const std::string expected = "runs/" + cell.name + "/" + std::to_string(row.seed);
    if (row.folder != expected)
      throw Error({(folder_ / kDatabaseFile).string(), 0}, "run " + std::to_string(row.id) + "'s folder is \"" +
                                                               row.folder + "\", not the study's " + expected +
                                                               "; the database was edited");
    const fs::path runFolder = folder_ / row.folder;
    const StudyRobot& robot = study_.robots[cell.robot];
    KeyedGait keyed = keyedConfiguration(parseRobotXml(robot.xml, robot.file.string(), robot.file.parent_path()).robot,
                                         study_.base.protocol);
    keyed.model = gaitModels().get(cell.gaitModel);
    std::error_code ec;
    if (fs::is_directory(runFolder, ec)) removeStaleTemporaries(runFolder, runFileNames(keyed));
    const double cpuStart = processCpuSeconds();
    auto cpu = [&] { return row.cpuSeconds + (processCpuSeconds() - cpuStart); };
    std::optional<EvolutionRun> run;
    if (fs::exists(runFolder / "checkpoint.bin")) {
      run.emplace(EvolutionRun::resume(runFolder, evaluator));
      if (options_.note)
        options_.note("resuming " + row.cell + " seed " + std::to_string(row.seed) + " at generation " +
                      std::to_string(run->generation()));
    } else {
      removeUnfinishedRunStart(runFolder, keyed);
      run.emplace(EvolutionRun::create(runFolder, study_.robots[cell.robot].file, study_.configFor(cell, row.seed),
                                       false, evaluator));
    }
    database_->markRunning(row.id);
    // Every generation the run holds, again: a kill between a checkpoint and its row loses nothing.
    for (const auto& r : run->log()) database_->recordGeneration(row.id, r, cpu());
    report(row, run->log().back(), false);
    run->run([&](const GenerationRecord& r) {
      database_->recordGeneration(row.id, r, cpu());
      report(row, r, false);
    });
    database_->finishRun(row.id, formatGenotype(run->best()), 100 * run->bestSpeed(), cpu());
    report(row, run->log().back(), true);
  }

  void report(const RunRow& row, const GenerationRecord& r, bool finished) {
    if (!options_.progress) return;
    const auto now = std::chrono::steady_clock::now();
    const unsigned generations = study_.base.generations;
    // Each run has generations + 1 evaluated populations; the rate is this session's.
    const double doneHere = static_cast<double>(generationsHere_);
    if (!finished) ++generationsHere_;
    StudyProgress p;
    p.cells = study_.cells.size();
    p.runs = runs_.size();
    p.runsDone = runsDone_ + (finished ? 1 : 0);
    p.cellsDone = cellsDone(row, finished);
    p.cell = row.cell;
    p.seed = row.seed;
    p.generation = r;
    p.generations = generations;
    p.runFinished = finished;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    if (doneHere > 1) {
      const double left = static_cast<double>((runs_.size() - p.runsDone) * (generations + 1)) -
                          (finished ? 0 : static_cast<double>(r.generation + 1));
      p.etaSeconds = std::max(0.0, left) * elapsed / doneHere;
    }
    options_.progress(p);
  }

  // The cells whose every run is done, the current one's too once `finished`.
  std::size_t cellsDone(const RunRow& current, bool finished) {
    return cellsDone_ + (finished && runsLeft_[current.cell] == 1 ? 1 : 0);
  }

  const StudyDefinition& study_;
  fs::path folder_;
  const std::function<pagmo::bfe(std::size_t)>& evaluatorFor_;
  const StudyRunOptions& options_;
  std::unique_ptr<FolderLock> lock_;
  std::optional<StudyDatabase> database_;
  std::vector<RunRow> runs_;
  std::size_t runsDone_ = 0;
  std::map<std::string, std::size_t> runsLeft_;  // per cell: the runs not done
  std::size_t cellsDone_ = 0;
  std::size_t generationsHere_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

void runStudy(const StudyDefinition& study, const fs::path& folder,
              const std::function<pagmo::bfe(std::size_t)>& evaluatorFor, const StudyRunOptions& options) {
  StudyRunner(study, folder, evaluatorFor, options).run();
}

void runStudy(const StudyDefinition& study, const fs::path& folder, const pagmo::bfe& evaluator,
              const StudyRunOptions& options) {
  runStudy(
      study, folder, [&](std::size_t) { return evaluator; }, options);
}

}  // namespace hormodular::study
