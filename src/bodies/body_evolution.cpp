// SPDX-License-Identifier: GPL-3.0-or-later
#include "bodies/body_evolution.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <thread>

#include "bodies/body_database.hpp"
#include "bodies/body_gait.hpp"
#include "evolve/run_folder.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/portable_random.hpp"
#include "hormodular/topology/module_overlap.hpp"
#include "hormodular/topology/robot_writer.hpp"

namespace hormodular::bodies {

namespace fs = std::filesystem;

namespace {

constexpr const char* kRunJson = "run.json";
constexpr const char* kBodiesFolder = "bodies";
constexpr const char* kLogFile = "log.csv";

// Seeds of independent streams: the run's seed mixed with what the stream is for (SplitMix64).
std::uint64_t mixSeed(std::uint64_t seed, std::uint64_t stream, std::uint64_t purpose) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + stream * 0xBF58476D1CE4E5B9ull + purpose * 0x94D049BB133111EBull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
enum Purpose : std::uint64_t { kBatchStream = 1, kInnerSearch = 2, kStartBody = 3 };

double scoreOf(const BodyRecord& b) {
  return b.ok ? b.score : -std::numeric_limits<double>::infinity();
}

bool better(const BodyRecord& a, const BodyRecord& b) {
  if (scoreOf(a) != scoreOf(b)) return scoreOf(a) > scoreOf(b);
  return a.id < b.id;
}

RobotPtr robotOf(const BodyRecord& b) {
  return parseRobotXml(b.robotXml, "B" + std::to_string(b.id) + ".xml", {}).robot;
}

// Who may be a parent: the survivors (generational) or the archive's elites (MAP-Elites), rebuilt
// from the bodies alone, so that a resumed run continues exactly where it was.
class Selection {
 public:
  explicit Selection(const BodyEvolutionConfig& config) : config_(config) {
    for (const auto& name : config.descriptors) axes_.push_back(bodyDescriptors().get(name, "--descriptors"));
  }

  void addBatch(const std::vector<const BodyRecord*>& batch) {
    for (const BodyRecord* b : batch) {
      const auto cell = cellOf(*b);
      reached_[cell] = true;
      if (!b->ok) continue;
      auto [it, inserted] = archive_.try_emplace(cell, b);
      if (!inserted && better(*b, *it->second)) it->second = b;
    }
    if (config_.algorithm == "generational") {
      population_.insert(population_.end(), batch.begin(), batch.end());
      std::sort(population_.begin(), population_.end(), [](auto* a, auto* b) { return better(*a, *b); });
      if (population_.size() > config_.population) population_.resize(config_.population);
    }
  }

  std::vector<const BodyRecord*> parents() const {
    if (config_.algorithm == "generational") return population_;
    std::vector<const BodyRecord*> elites;
    for (const auto& [cell, body] : archive_) elites.push_back(body);
    return elites;
  }

  const BodyRecord* pick(PortableRandom& random) const {
    const auto pool = parents();
    if (pool.empty()) return nullptr;
    const BodyRecord* first = pool[static_cast<size_t>(random.below(static_cast<int>(pool.size())))];
    if (config_.algorithm != "generational") return first;
    const BodyRecord* second = pool[static_cast<size_t>(random.below(static_cast<int>(pool.size())))];
    return better(*first, *second) ? first : second;  // a tournament of two
  }

  std::pair<int, int> cellOf(const BodyRecord& b) const {
    const RobotPtr robot = robotOf(b);
    const auto place = [&](size_t axis) {
      const auto [low, high] = axes_[axis]->range(config_.limits);
      return std::clamp(axes_[axis]->value(*robot), low, high);
    };
    return {place(0), place(1)};
  }

  BatchRecord record(int batch, int bodies) const {
    BatchRecord r;
    r.batch = batch;
    r.bodies = bodies;
    const auto pool = parents();
    double total = 0;
    int counted = 0;
    r.best = 0;
    for (const BodyRecord* b : pool)
      if (b->ok) {
        r.best = counted == 0 ? b->score : std::max(r.best, b->score);
        total += b->score;
        ++counted;
      }
    r.mean = counted ? total / counted : 0;
    r.coverage = static_cast<int>(archive_.size());
    for (const auto& [cell, body] : archive_) r.qdScore += std::max(0.0, body->score);
    return r;
  }

  std::vector<BodyDatabase::Cell> cells() const {
    std::vector<BodyDatabase::Cell> out;
    for (const auto& [cell, body] : archive_) out.push_back({cell.first, cell.second, body->id});
    return out;
  }

 private:
  const BodyEvolutionConfig& config_;
  std::vector<std::shared_ptr<const BodyDescriptor>> axes_;
  std::map<std::pair<int, int>, const BodyRecord*> archive_;
  std::map<std::pair<int, int>, bool> reached_;
  std::vector<const BodyRecord*> population_;
};

std::string bodyName(int id) {
  return "B" + std::to_string(id);
}

// A body to evaluate: its robot and lineage, before its result.
BodyRecord plannedBody(int id, int batch, const RobotDescription& robot, const std::string& operation,
                       std::optional<int> parent, std::optional<int> otherParent) {
  BodyRecord b;
  b.id = id;
  b.batch = batch;
  b.operation = operation;
  b.parent = parent;
  b.otherParent = otherParent;
  RobotDraft draft = draftOf(robot);
  draft.name = bodyName(id);
  draft.gaitTableFolder = bodyName(id);
  draft.frequencyTable.reset();
  draft.serialPort.reset();
  const RobotPtr named = RobotDescription::validate(draft);
  RobotXmlOptions options;
  options.comment = "Body " + bodyName(id) + " of a body-evolution run (" + operation + "); its gait: " + bodyName(id) +
                    "/ (docs/bodies.md)";
  b.robotXml = robotXml(*named, options);
  b.modules = robot.moduleCount();
  b.limbs = limbCount(robot);
  b.depth = bodyDepth(robot);
  return b;
}

// The run's database; a new one is made whole beside its place and renamed into it, so that a run
// killed while making it leaves none (and --resume makes it), never a half-made one.
std::unique_ptr<BodyDatabase> openDatabase(const fs::path& folder) {
  const fs::path file = folder / kBodiesDatabase, fresh = folder / (std::string(kBodiesDatabase) + ".new");
  fs::remove(fresh);  // a killed run's: the folder is locked, the name is ours
  if (!fs::exists(file)) {
    BodyDatabase{fresh, BodyDatabase::Mode::Create};
    fs::rename(fresh, file);
  }
  return std::make_unique<BodyDatabase>(file, BodyDatabase::Mode::Continue);
}

// What a killed run left half written beside the body files and in the gait folders (OutputFile's
// .NAME.part-PID-N…): those bodies are made again on resume. Only for a folder this process locked.
void removeHalfWrittenBodies(const fs::path& folder, unsigned bodies) {
  std::vector<std::string> names;
  for (unsigned id = 1; id <= bodies; ++id) names.push_back(bodyName(static_cast<int>(id)) + ".xml");
  removeStaleTemporaries(folder / kBodiesFolder, names);
  std::error_code ec;
  std::vector<fs::path> stale;
  for (const auto& gaits : fs::directory_iterator(folder / kBodiesFolder, ec)) {
    if (!gaits.is_directory(ec) || gaits.is_symlink(ec)) continue;
    for (const auto& entry : fs::directory_iterator(gaits.path(), ec)) {
      const std::string name = entry.path().filename().string();
      if (entry.is_regular_file(ec) && name.starts_with(".") && name.find(".part-") != std::string::npos)
        stale.push_back(entry.path());
    }
  }
  for (const auto& file : stale) fs::remove(file, ec);
}

}  // namespace

fs::path bodyFile(const fs::path& folder, int id) {
  return folder / kBodiesFolder / (bodyName(id) + ".xml");
}

fs::path bodyGaitFolder(const fs::path& folder, int id) {
  return folder / kBodiesFolder / bodyName(id);
}

struct BodyEvolution::State {
  fs::path folder;
  BodyEvolutionConfig config;
  std::unique_ptr<FolderLock> lock;
  std::unique_ptr<BodyDatabase> db;
  // The bodies evaluated: a resumed run's from the database (its last batch may miss some); in a run,
  // by id - 1, every batch before the one being evaluated (the parents), stable in place.
  std::deque<BodyRecord> bodies;
  std::vector<BatchRecord> log;

  std::vector<BodyRecord> planBatch(int batch, int firstId, int count, const Selection& selection) const;
  void evaluate(std::vector<BodyRecord> planned, unsigned workers, const std::function<void(const BodyRecord&)>& done,
                const std::atomic<bool>* stop, const RemoteEvaluator& remote);
  void writeLog() const;
};

std::vector<BodyRecord> BodyEvolution::State::planBatch(int batch, int firstId, int count,
                                                        const Selection& selection) const {
  const ModuleShape& module = config.settings.module;
  PortableRandom random(mixSeed(config.seed, static_cast<std::uint64_t>(batch), kBatchStream));
  std::vector<BodyRecord> planned;
  std::vector<RobotPtr> given;
  for (size_t i = 0; i < config.startBodies.size(); ++i)
    given.push_back(parseRobotXml(config.startBodies[i], config.startFiles.at(i), {}).robot);
  for (int k = 0; k < count; ++k) {
    const int id = firstId + k;
    const std::string name = bodyName(id);
    if (batch == 0) {
      if (static_cast<size_t>(k) < given.size()) {
        planned.push_back(plannedBody(id, batch, *given[static_cast<size_t>(k)], "given", std::nullopt, std::nullopt));
        continue;
      }
      if (!given.empty()) {
        const size_t from = static_cast<size_t>(k) % given.size();
        if (auto child = mutateBody(*given[from], random.next(), config.limits, module, name)) {
          planned.push_back(plannedBody(id, batch, *child->robot, std::string(hormodular::name(child->operation)),
                                        std::nullopt, std::nullopt));
          continue;
        }
      }
      const RobotPtr body =
          randomBody(mixSeed(config.seed, static_cast<std::uint64_t>(id), kStartBody), config.limits, module, name);
      planned.push_back(plannedBody(id, batch, *body, "random", std::nullopt, std::nullopt));
      continue;
    }
    std::optional<BodyChild> child;
    const BodyRecord* parent = nullptr;
    const BodyRecord* other = nullptr;
    for (int attempt = 0; attempt < 20 && !child; ++attempt) {
      parent = selection.pick(random);
      if (!parent) break;
      const bool cross = static_cast<double>(random.next() >> 11) * 0x1.0p-53 < config.crossover;
      other = cross ? selection.pick(random) : nullptr;
      if (other && other != parent)
        child = crossoverBodies(*robotOf(*parent), *robotOf(*other), random.next(), config.limits, module, name);
      else {
        other = nullptr;
        child = mutateBody(*robotOf(*parent), random.next(), config.limits, module, name);
      }
    }
    if (!child) {  // no parent yet (every body failed) or none that varies within the limits
      const RobotPtr body =
          randomBody(mixSeed(config.seed, static_cast<std::uint64_t>(id), kStartBody), config.limits, module, name);
      planned.push_back(plannedBody(id, batch, *body, "random", std::nullopt, std::nullopt));
      continue;
    }
    planned.push_back(plannedBody(id, batch, *child->robot, std::string(hormodular::name(child->operation)), parent->id,
                                  other ? std::optional<int>(other->id) : std::nullopt));
  }
  return planned;
}

void BodyEvolution::State::evaluate(std::vector<BodyRecord> planned, unsigned workers,
                                    const std::function<void(const BodyRecord&)>& done, const std::atomic<bool>* stop,
                                    const RemoteEvaluator& remote) {
  std::vector<nlohmann::json> tasks;
  for (const BodyRecord& b : planned) {
    std::optional<nlohmann::json> inherited;
    if (config.lamarckian && b.parent) {
      const BodyRecord& parent = bodies.at(static_cast<size_t>(*b.parent - 1));
      if (parent.ok) inherited = parent.gait;
    }
    tasks.push_back(bodyTask(config, b.robotXml, bodyName(b.id),
                             mixSeed(config.seed, static_cast<std::uint64_t>(b.id), kInnerSearch),
                             inherited ? &*inherited : nullptr));
  }
  std::mutex mutex;
  // A body's result: its files, its row, then the caller hears of it (one at a time).
  const auto finish = [&](size_t i, const nlohmann::json& result) {
    std::lock_guard lock(mutex);
    BodyRecord& b = planned.at(i);
    b.ok = result.at("ok").get<bool>();
    b.failure = result.at("failure").get<std::string>();
    b.score = b.ok ? result.at("score").get<double>() : std::nan("");
    b.evaluations = result.at("evaluations").get<unsigned long>();
    b.seconds = result.at("seconds").get<double>();
    b.buildSeconds = result.at("build_seconds").get<double>();
    b.gait = result.at("gait");
    writeFileAtomically(bodyFile(folder, b.id), b.robotXml);
    if (b.ok) {
      const KeyedGait gait = keyedGaitOf(b.gait, config.gaitModel, bodyName(b.id));
      b.signature = signatureText(gait.configuration);
      writeKeyedGait(gait, bodyGaitFolder(folder, b.id));
    }
    db->add(b);
    done(b);
  };
  if (remote) {
    remote(tasks, finish);
    return;
  }
  std::exception_ptr failure;
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  const auto work = [&] {
    for (size_t i; (i = next++) < tasks.size();) {
      if (failed || (stop && *stop)) return;
      try {
        finish(i, evaluateBodyTask(tasks[i]));
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!failure) failure = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> threads;
  for (unsigned w = 1; w < std::min<unsigned>(workers, static_cast<unsigned>(tasks.size())); ++w)
    threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
}

void BodyEvolution::State::writeLog() const {
  std::string csv = "batch,bodies,best_cm_s,mean_cm_s,coverage,qd_score,elapsed_s\n";
  for (const BatchRecord& r : log)
    csv += std::to_string(r.batch) + "," + std::to_string(r.bodies) + "," + formatNumber(r.best) + "," +
           formatNumber(r.mean) + "," + std::to_string(r.coverage) + "," + formatNumber(r.qdScore) + "," +
           formatNumber(r.elapsed) + "\n";
  writeFileAtomically(folder / kLogFile, csv);
}

BodyEvolution::BodyEvolution(std::unique_ptr<State> state) : state_(std::move(state)) {}
BodyEvolution::BodyEvolution(BodyEvolution&&) noexcept = default;
BodyEvolution::~BodyEvolution() = default;

BodyEvolution BodyEvolution::create(const fs::path& folder, const BodyEvolutionConfig& config, app::OptionStyle style) {
  config.validate(style);
  try {  // the largest body the limits allow must exist, or the run would stop when it first draws one
    BodyLimits largest = config.limits;
    largest.minModules = largest.maxModules;
    randomBody(config.seed, largest, config.settings.module, "largest");
  } catch (const Error& e) {
    throw Error(app::spelled("--modules", style) + " and " + app::spelled("--max-depth", style) + ": " + e.message());
  }
  for (size_t i = 0; i < config.startBodies.size(); ++i) {
    const RobotPtr body = parseRobotXml(config.startBodies[i], config.startFiles.at(i), {}).robot;
    if (const auto why = config.limits.violation(*body, "--modules"); !why.empty())
      throw Error({config.startFiles[i], 0}, why);
    requireModulesApart(*body, config.settings.module);
  }
  const auto made = missingFolders(folder);
  fs::create_directories(folder);
  auto state = std::make_unique<State>();
  state->folder = folder;
  state->config = config;
  state->lock = std::make_unique<FolderLock>(folder);
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.path().filename() != FolderLock::kFileName) {
      state->lock->removeIfCreated();
      for (const auto& m : made) fs::remove(m);
      throw Error({folder.string(), 0}, "--out: this folder holds " + entry.path().filename().string() +
                                            " (and maybe more); a body-evolution run starts in an empty or new "
                                            "folder, or continues with --resume");
    }
  writeFileAtomically(folder / kRunJson, config.toJson().dump(2) + "\n");
  fs::create_directories(folder / kBodiesFolder);
  state->db = openDatabase(folder);
  return BodyEvolution(std::move(state));
}

BodyEvolution BodyEvolution::resume(const fs::path& folder, app::OptionStyle style) {
  if (!fs::is_regular_file(folder / kRunJson))
    throw Error({folder.string(), 0},
                app::spelled("--resume", style) + ": not a body-evolution run folder (no run.json)");
  auto state = std::make_unique<State>();
  state->folder = folder;
  state->lock = std::make_unique<FolderLock>(folder);
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(readTextFile(folder / kRunJson));
  } catch (const nlohmann::json::exception& e) {
    throw Error({(folder / kRunJson).string(), 0}, std::string("not JSON: ") + e.what());
  }
  state->config = BodyEvolutionConfig::fromJson(json, (folder / kRunJson).string());
  state->db = openDatabase(folder);  // a run killed before it made its database makes it now
  fs::create_directories(folder / kBodiesFolder);
  removeHalfWrittenBodies(folder, state->config.bodies);
  for (auto& b : state->db->bodies()) state->bodies.push_back(std::move(b));
  state->log = state->db->batches();
  return BodyEvolution(std::move(state));
}

void BodyEvolution::run(unsigned workers, const std::function<void(const Progress&)>& onProgress,
                        const std::atomic<bool>* stop, const RemoteEvaluator& remote) {
  State& s = *state_;
  const auto start = std::chrono::steady_clock::now();
  const double before = s.log.empty() ? 0 : s.log.back().elapsed;
  const auto elapsed = [&] {
    return before + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  std::map<int, BodyRecord> done;
  for (auto& b : s.bodies) done[b.id] = std::move(b);
  s.bodies.clear();
  Selection selection(s.config);
  std::deque<BodyRecord>& all = s.bodies;  // by id - 1; push_back keeps the selection's pointers valid
  int startedWith = static_cast<int>(done.size()), evaluatedNow = 0;
  const int total = static_cast<int>(s.config.bodies);
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& [id, b] : done)
    if (b.ok) best = std::max(best, b.score);
  for (int batch = 0, firstId = 1; firstId <= total; ++batch) {
    const int size = std::min<int>(
        batch == 0 ? static_cast<int>(s.config.population) : static_cast<int>(s.config.batch), total - firstId + 1);
    std::vector<BodyRecord> planned = s.planBatch(batch, firstId, size, selection);
    std::vector<BodyRecord> pending;
    for (BodyRecord& b : planned) {
      const auto it = done.find(b.id);
      if (it == done.end()) {
        pending.push_back(b);
        continue;
      }
      if (it->second.robotXml != b.robotXml)
        throw Error({(s.folder / kBodiesDatabase).string(), 0},
                    "body " + bodyName(b.id) +
                        " in the database is not the body this run makes there: the folder "
                        "mixes two runs");
      b = it->second;
    }
    // The parents of this batch are in `all` (s.bodies) already: evaluate() reads their gaits there.
    s.evaluate(
        pending, workers,
        [&](const BodyRecord& b) {
          done[b.id] = b;
          ++evaluatedNow;
          if (b.ok) best = std::max(best, b.score);
          if (onProgress) {
            Progress p;
            p.bodiesDone = startedWith + evaluatedNow;
            p.bodiesTotal = total;
            p.best = std::isfinite(best) ? best : 0;
            p.elapsed = elapsed();
            p.eta = (p.elapsed - before) / evaluatedNow * (total - p.bodiesDone);  // at this session's pace
            onProgress(p);
          }
        },
        stop, remote);
    if (stop && *stop) break;
    for (const BodyRecord& b : planned) {  // kept once: in `all` from now on
      all.push_back(std::move(done.at(b.id)));
      done.erase(b.id);
    }
    std::vector<const BodyRecord*> members;
    for (size_t i = all.size() - planned.size(); i < all.size(); ++i) members.push_back(&all[i]);
    selection.addBatch(members);
    if (static_cast<int>(s.log.size()) <= batch) {
      BatchRecord r = selection.record(batch, static_cast<int>(all.size()));
      r.elapsed = elapsed();
      s.db->addBatch(r);
      s.db->replaceArchive(selection.cells());
      s.log.push_back(r);
      s.writeLog();
    }
    firstId += size;
  }
}

const BodyEvolutionConfig& BodyEvolution::config() const {
  return state_->config;
}
const fs::path& BodyEvolution::folder() const {
  return state_->folder;
}
std::vector<BodyRecord> BodyEvolution::bodies() const {
  return state_->db->bodies();
}
std::vector<BatchRecord> BodyEvolution::log() const {
  return state_->log;
}
std::optional<BodyRecord> BodyEvolution::best() const {
  std::optional<BodyRecord> best;
  for (const BodyRecord& b : bodies())
    if (b.ok && (!best || better(b, *best))) best = b;
  return best;
}

}  // namespace hormodular::bodies
