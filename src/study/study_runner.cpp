// SPDX-License-Identifier: GPL-3.0-or-later
#include "study/study_runner.hpp"

#include <sys/resource.h>

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>

#include "bodies/body_evolution.hpp"
#include "evolve/run_folder.hpp"
#include "hormodular/files.hpp"
#include "hormodular/gait/gait_model.hpp"
#include "hormodular/gait/genotype.hpp"
#include "hormodular/hormones/keyed_gait.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/topology/robot_description.hpp"
#include "study/statistics.hpp"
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

// A body run's batch as a generation: its number, the inner evaluations of every body so far, the
// best, median, mean and worst of the batch's own bodies that could be evaluated (0 when none).
GenerationRecord batchGeneration(const bodies::BatchRecord& batch, const std::vector<bodies::BodyRecord>& bodies) {
  GenerationRecord g;
  g.generation = static_cast<unsigned>(batch.batch);
  g.elapsed = batch.elapsed;
  std::vector<double> scores;
  for (const auto& b : bodies) {
    if (b.id > batch.bodies) continue;
    g.evaluations += b.evaluations;
    if (b.batch == batch.batch && b.ok) scores.push_back(b.score);
  }
  if (scores.empty()) return g;
  std::sort(scores.begin(), scores.end());
  g.best = scores.back();
  g.worst = scores.front();
  double total = 0;
  for (const double v : scores) total += v;
  g.mean = total / static_cast<double>(scores.size());
  g.median = quantile(scores, 0.5);
  return g;
}

// A body run's best_genotypes text: the genes of its best body's gait as a genotype file writes
// them (comments, then rows of numbers: one per hormone key, then the frequency), so that readers of
// genotypes read it; the comments name the body's robot file and gait folder in the run folder.
std::string bestBodyText(const std::optional<bodies::BodyRecord>& best) {
  if (!best) return "# hormodular best body: none, no body of this run could be evaluated\n";
  const std::string name = "B" + std::to_string(best->id);
  std::string keys;
  for (const auto& set : best->gait.at("sets")) keys += " " + set.at("key").dump();
  std::string out = "# hormodular best body: " + name + " (bodies/" + name +
                    ".xml of the run folder, its gait folder bodies/" + name + "/), " + std::to_string(best->modules) +
                    " modules, " + formatNumber(best->score) +
                    " cm/s\n# its gait: one line per hormone key (A O Phi in degrees, then the gait model's columns), "
                    "then the frequency f (Hz); the keys:" +
                    keys + "\n";
  for (const auto& set : best->gait.at("sets")) {
    std::string row;
    for (const auto& v : set.at("params")) row += (row.empty() ? "" : " ") + formatNumber(v.get<double>());
    out += row + "\n";
  }
  return out + formatNumber(best->gait.at("frequency").get<double>()) + "\n";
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
      current_ = i;
      if (cellNamed(runs_[i].cell).bodies)
        runBodies(runs_[i]);
      else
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

  // The run's folder, as the database names it: the study's runs/CELL/SEED, or refused.
  fs::path runFolderOf(const RunRow& row, const StudyCell& cell) const {
    const std::string expected = "runs/" + cell.name + "/" + std::to_string(row.seed);
    if (row.folder != expected)
      throw Error({(folder_ / kDatabaseFile).string(), 0}, "run " + std::to_string(row.id) + "'s folder is \"" +
                                                               row.folder + "\", not the study's " + expected +
                                                               "; the database was edited");
    return folder_ / row.folder;
  }

  // A body cell's run: an evolve-body run in its folder, its batches the run's generations.
  void runBodies(const RunRow& row) {
    const StudyCell& cell = cellNamed(row.cell);
    const fs::path runFolder = runFolderOf(row, cell);
    const double cpuStart = processCpuSeconds();
    auto cpu = [&] { return row.cpuSeconds + (processCpuSeconds() - cpuStart); };
    std::optional<bodies::BodyEvolution> run;
    std::error_code ec;
    if (fs::is_regular_file(runFolder / "run.json", ec)) {
      run.emplace(bodies::BodyEvolution::resume(runFolder));
      if (options_.note)
        options_.note("resuming " + row.cell + " seed " + std::to_string(row.seed) + " after " +
                      std::to_string(run->bodies().size()) + " bodies");
    } else {
      // Killed before its run.json was in place: nothing of it is kept but what the start writes.
      if (fs::is_directory(runFolder, ec)) removeStaleTemporaries(runFolder, {"run.json"});
      run.emplace(bodies::BodyEvolution::create(runFolder, study_.bodyConfigFor(cell, row.seed)));
    }
    database_->markRunning(row.id);
    // Every batch the run holds, again: a kill between a batch and its row loses nothing.
    std::size_t recorded = 0;
    const auto recordBatches = [&] {
      const auto log = run->log();
      if (log.size() <= recorded) return;
      const auto evaluated = run->bodies();
      for (; recorded < log.size(); ++recorded)
        database_->recordGeneration(row.id, batchGeneration(log[recorded], evaluated), cpu());
    };
    recordBatches();
    const auto& config = run->config();
    const auto lastGeneration = [&] {
      return recorded == 0 ? GenerationRecord{} : batchGeneration(run->log().back(), run->bodies());
    };
    GenerationRecord last = lastGeneration();
    reportBodies(row, last, static_cast<int>(run->bodies().size()), static_cast<int>(config.bodies), false);
    run->run(
        options_.bodyWorkers,
        [&](const bodies::Progress& p) {
          if (run->log().size() > recorded) {
            recordBatches();
            last = lastGeneration();
          }
          reportBodies(row, last, p.bodiesDone, p.bodiesTotal, false);
        },
        options_.stop);
    recordBatches();
    if (options_.stop && *options_.stop)
      throw Error("the study was stopped during " + row.cell + " seed " + std::to_string(row.seed) + "; resume it");
    const auto best = run->best();
    database_->finishRun(row.id, bestBodyText(best), best ? best->score : 0, cpu());
    reportBodies(row, lastGeneration(), static_cast<int>(config.bodies), static_cast<int>(config.bodies), true);
  }

  void runOne(const RunRow& row, const pagmo::bfe& evaluator) {
    const StudyCell& cell = cellNamed(row.cell);
    const fs::path runFolder = runFolderOf(row, cell);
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
    for (const auto& r : run->log()) database_->recordGeneration(row.id, scored(r), cpu());
    report(row, scored(run->log().back()), false);
    run->run([&](const GenerationRecord& r) {
      database_->recordGeneration(row.id, scored(r), cpu());
      report(row, scored(r), false);
    });
    const double score =
        study_.base.evaluation.objectives.empty() ? run->bestShownScore() : run->log().back().hypervolume;
    database_->finishRun(row.id, formatGenotype(run->best()), score, cpu());
    report(row, scored(run->log().back()), true);
  }

  // A generation as the study compares it: a study of several objectives scores each generation by
  // its front's hypervolume (in the columns a speed study keeps the speeds in).
  GenerationRecord scored(const GenerationRecord& r) const {
    if (study_.base.evaluation.objectives.empty()) return r;
    GenerationRecord h = r;
    h.best = h.mean = h.worst = h.median = r.hypervolume;
    return h;
  }

  // The work of a run in simulated seconds, what the ETA is reckoned in: a body run's weighs its
  // bodies' inner searches, a robot's its generations.
  double workOf(const RunRow& row) const {
    const StudyCell& cell = cellNamed(row.cell);
    if (cell.bodies) {
      const auto& c = study_.bodyCells[*cell.bodies].config;
      return static_cast<double>(c.bodies) * c.innerBudget * c.evaluationTime;
    }
    return static_cast<double>(study_.base.generations + 1) * study_.base.population * study_.base.evaluationTime;
  }

  void report(const RunRow& row, const GenerationRecord& r, bool finished) {
    StudyProgress p;
    p.generation = r;
    p.generations = study_.base.generations;
    // Each run has generations + 1 evaluated populations.
    const double done = finished ? 1 : static_cast<double>(r.generation + 1) / (study_.base.generations + 1);
    publish(p, row, done, finished ? 0 : workOf(row) / (study_.base.generations + 1), finished);
  }

  void reportBodies(const RunRow& row, const GenerationRecord& last, int done, int total, bool finished) {
    const auto& c = study_.bodyCells[*cellNamed(row.cell).bodies].config;
    StudyProgress p;
    p.generation = last;
    const unsigned first = std::min(c.population, c.bodies);
    p.generations = (c.bodies - first + c.batch - 1) / c.batch;  // the last batch's number
    p.bodiesDone = done;
    p.bodies = total;
    const double step = finished || done == 0 ? 0 : c.innerBudget * c.evaluationTime;
    publish(p, row, total > 0 ? static_cast<double>(done) / total : 1, step, finished);
  }

  // `p` with the study's counts and an ETA from this session's rate; `done`: the share of the
  // current run done, `step`: the work this report stands for.
  void publish(StudyProgress p, const RunRow& row, double done, double step, bool finished) {
    if (!options_.progress) return;
    const auto now = std::chrono::steady_clock::now();
    workHere_ += step;
    if (step > 0) ++reportsHere_;
    p.cells = study_.cells.size();
    p.runs = runs_.size();
    p.runsDone = runsDone_ + (finished ? 1 : 0);
    p.cellsDone = cellsDone(row, finished);
    p.cell = row.cell;
    p.seed = row.seed;
    p.runFinished = finished;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    if (reportsHere_ > 1) {
      double left = (1 - done) * workOf(row);
      for (std::size_t j = current_ + 1; j < runs_.size(); ++j)
        if (runs_[j].status != "done") left += workOf(runs_[j]);
      p.etaSeconds = std::max(0.0, left) * elapsed / workHere_;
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
  std::size_t current_ = 0;      // the run in progress, in runs_
  double workHere_ = 0;          // simulated seconds run in this session
  std::size_t reportsHere_ = 0;  // progress reports with work in this session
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
