// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/evolve/evolution.hpp"

#include <algorithm>
#include <boost/archive/binary_iarchive.hpp>
#include <boost/archive/binary_oarchive.hpp>
#include <boost/serialization/vector.hpp>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/bee_colony.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/population.hpp>
#include <sstream>

#include "evolve/batch_de.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/keyed_gait.hpp"
#include "util/json_input.hpp"

namespace hormodular {

namespace fs = std::filesystem;

namespace {

constexpr const char* kRunFile = "run.json";
constexpr const char* kCheckpointFile = "checkpoint.bin";
// A text header (magic, payload size, checksum) and a Boost binary archive: binary because some
// algorithms' state (pagmo's cmaes) holds values, NaN among them, that a text archive cannot read back.
// 3: a generation's row holds the median too; 2 (round 3) is read with the medians unknown.
constexpr const char* kCheckpointMagic = "hormodular-checkpoint-3";
constexpr const char* kCheckpointMagicWithoutMedians = "hormodular-checkpoint-2";

struct AlgorithmInfo {
  const char* name;
  unsigned minimumPopulation;
};
constexpr AlgorithmInfo kAlgorithms[] = {{"de", 5}, {"sade", 7}, {"cmaes", 5}, {"pso_gen", 2}, {"bee_colony", 2}};

pagmo::algorithm makeAlgorithm(const EvolutionConfig& c, const pagmo::bfe& evaluator) {
  const unsigned seed = c.seed + 1;  // the population is drawn with `seed`, the algorithm with seed + 1
  if (c.algorithm == "de") {
    BatchDe de(1, 1.0, 0.9, seed);
    de.set_bfe(evaluator);
    return pagmo::algorithm(de);
  }
  if (c.algorithm == "sade") return pagmo::algorithm(pagmo::sade(1, 7, 1, 0, 0, true, seed));
  if (c.algorithm == "cmaes") return pagmo::algorithm(pagmo::cmaes(1, -1, -1, -1, -1, 0.5, 0, 0, true, true, seed));
  if (c.algorithm == "pso_gen") {
    pagmo::pso_gen pso(1, 0.7298, 2.05, 2.05, 0.5, 5, 2, 4, true, seed);
    pso.set_bfe(evaluator);
    return pagmo::algorithm(pso);
  }
  if (c.algorithm == "bee_colony") return pagmo::algorithm(pagmo::bee_colony(1, 20, seed));
  throw Error("unknown algorithm \"" + c.algorithm + "\"");
}

void attachEvaluator(pagmo::algorithm& algorithm, const pagmo::bfe& evaluator) {
  if (auto* de = algorithm.extract<BatchDe>()) de->set_bfe(evaluator);
  if (auto* pso = algorithm.extract<pagmo::pso_gen>()) pso->set_bfe(evaluator);
}

std::string fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  std::ostringstream out;
  out << std::hex << std::setw(16) << std::setfill('0') << h;
  return out.str();
}

nlohmann::json configToJson(const EvolutionConfig& c, const RobotDescription& robot) {
  nlohmann::json j = {{"format", "hormodular-evolution-1"}, {"robot", robot.name()},
                      {"modules", robot.moduleCount()},     {"algorithm", c.algorithm},
                      {"population", c.population},         {"generations", c.generations},
                      {"eval_time_s", c.evaluationTime},    {"seed", c.seed},
                      {"bounds", c.bounds.toString()},      {"protocol", protocolName(c.protocol)}};
  // Written only when they differ from round 2's runs (the sinusoid, open loop), which have none.
  if (c.evaluation.gaitModel != kDefaultGaitModelName) j["gait_model"] = c.evaluation.gaitModel;
  if (!c.evaluation.terrains.empty()) {
    nlohmann::ordered_json terrains = nlohmann::ordered_json::array();
    for (const Terrain& t : c.evaluation.terrains) terrains.push_back(terrainSpec(t));
    j["terrains"] = terrains;
    j["aggregate"] = c.evaluation.aggregateMin ? "min" : "mean";
  }
  if (const auto& t = c.evaluation.transport; t.concurrent())
    j["transport"] = {{"loss", t.loss},          {"duplicate", t.duplicate},      {"latency_ms", t.latencyMs},
                      {"drift_ppm", t.driftPpm}, {"random_phase", t.randomPhase}, {"comm_period_s", t.commPeriod}};
  return j;
}

std::string robotFingerprint(const RobotDescription& robot) {
  std::ostringstream out;
  out << robot.moduleCount();
  for (const auto& m : robot.modules()) out << ';' << m.orientation.toString() << ':' << m.localId.value();
  return out.str();
}

// The files every run writes into its folder, whatever its protocol.
constexpr const char* kRunFiles[] = {kRunFile,    kCheckpointFile, "log.csv",     "best.genotype", "summary.json",
                                     "robot.xml", "settings.json", "fitness.png", "best.mp4"};

// The gait files a run keyed like `keyed` wrote into `folder`: thesis T<id>.txt and
// frequencies.txt; tree index.txt and the table the index names for the signature, only when that
// is one of the names a run gives it (index.txt can be edited: a name read there alone is no proof).
std::vector<fs::path> earlierGaitOutputs(const KeyedGait& keyed, const fs::path& folder) {
  if (!keyed.protocol.usesIndex()) return keyedGaitOutputs(keyed, folder);
  std::vector<fs::path> files{folder / kTreeIndexFile};
  if (const auto table = indexedTreeTable(folder, keyed.configuration)) {
    const auto names = treeTableNames(keyed.configuration, keyed.robotName);
    if (std::find(names.begin(), names.end(), table->filename().string()) != names.end()) files.push_back(*table);
  }
  return files;
}

// Every file the run in `folder` wrote there, and only those: what --force may remove. The gait
// files follow from the run's own robot.xml and protocol (run.json), never from a file name
// read in the folder; when those cannot be read, no gait file is removed.
std::vector<fs::path> runOutputs(const fs::path& folder) {
  std::vector<fs::path> files;
  for (const char* f : kRunFiles) files.push_back(folder / f);
  try {
    const auto run = parseJson(readTextFile(folder / kRunFile), (folder / kRunFile).string());
    // Round 1 runs have no protocol: they were made for the thesis protocol.
    const auto protocol = parseProtocol(run.contains("protocol") ? run.at("protocol").get<std::string>() : "thesis");
    const fs::path robotCopy = folder / "robot.xml";
    const auto robot = parseRobotXml(readTextFile(robotCopy), robotCopy.string(), folder).robot;
    if (protocol)
      for (auto& file : earlierGaitOutputs(keyedConfiguration(robot, *protocol), folder)) files.push_back(file);
  } catch (const std::exception&) {
    // An unreadable run.json or robot.xml, or a protocol that never keyed the robot: the gait
    // files stay, and a new run that would write over one of them is refused (checkGaitFilesFree).
  }
  return files;
}

bool contains(const std::vector<fs::path>& files, const fs::path& file) {
  return std::find(files.begin(), files.end(), file) != files.end();
}

// Throws Error, before anything is written or removed, when a gait file a new run keyed like
// `keyed` will write into `folder` (once `removed` are gone) is a file no earlier run wrote, or when
// a file left there would be read as one of the run's gaits.
void checkGaitFilesFree(const KeyedGait& keyed, const fs::path& folder, const std::vector<fs::path>& removed) {
  auto present = [&](const fs::path& file) {
    std::error_code ec;
    return fs::exists(fs::symlink_status(file, ec)) && !contains(removed, file);
  };
  auto refuse = [&](const fs::path& file, const std::string& why) {
    return Error({file.string(), 0}, why + " and no earlier run here wrote it; move it away or use a new folder");
  };
  const fs::path index = folder / kTreeIndexFile;
  if (present(index))
    throw refuse(index, keyed.protocol.usesIndex()
                            ? "this run would write its tree-protocol index here"
                            : "an index.txt makes the folder a tree-protocol gait folder, hiding this thesis run's "
                              "tables,");
  if (keyed.protocol.usesIndex()) {
    for (const auto& name : treeTableNames(keyed.configuration, keyed.robotName))
      if (!present(folder / name)) return;
    throw refuse(folder / treeTableNames(keyed.configuration, keyed.robotName).back(),
                 "this run would write its gait table here");
  }
  for (const auto& file : keyedGaitOutputs(keyed, folder))
    if (present(file)) throw refuse(file, "this run would write its gait table or frequencies here");
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (configurationOfTableFile(entry.path().filename().string()) && present(entry.path()))
      throw refuse(entry.path(), "a thesis-protocol run's folder would read this gait table as its own");
}

// Folders create_directories() is about to make for `folder`, the innermost first.
std::vector<fs::path> missingFolders(const fs::path& folder) {
  std::vector<fs::path> missing;
  std::error_code ec;
  for (fs::path f = folder; !f.empty() && !fs::exists(fs::symlink_status(f, ec)); f = f.parent_path()) {
    missing.push_back(f);
    if (f == f.parent_path()) break;
  }
  return missing;
}

}  // namespace

NumberRule evaluationTimeRule() {
  return NumberRule::positive(3600, " s");
}
NumberRule populationRule() {
  return NumberRule::wholeBetween(2, 100000);
}
NumberRule generationsRule() {
  return NumberRule::wholeBetween(1, 1000000);
}
NumberRule seedRule() {
  return NumberRule::wholeBetween(0, 4294967295.0);
}

std::vector<std::string> knownAlgorithms() {
  std::vector<std::string> names;
  for (const auto& a : kAlgorithms) names.push_back(a.name);
  return names;
}

bool parseAggregate(const std::string& text, std::size_t terrains, const std::string& option) {
  if (text != "mean" && text != "min") throw Error(option + ": \"" + text + "\" is not mean or min");
  if (text == "min" && terrains < 2) throw Error(option + ": one terrain has one speed; give several terrains");
  return text == "min";
}

void validateEvolutionConfig(const EvolutionConfig& c) {
  const AlgorithmInfo* info = nullptr;
  for (const auto& a : kAlgorithms)
    if (c.algorithm == a.name) info = &a;
  if (!info) {
    std::string list;
    for (const auto& a : kAlgorithms) list += std::string(list.empty() ? "" : ", ") + a.name;
    throw Error("unknown algorithm \"" + c.algorithm + "\" (known: " + list + ")");
  }
  if (c.population < info->minimumPopulation)
    throw Error("a population of " + std::to_string(c.population) + " is too small for " + c.algorithm +
                " (needs at least " + std::to_string(info->minimumPopulation) + ")");
  checkNumber(c.population, populationRule(), {}, "the population");
  checkNumber(c.generations, generationsRule(), {}, "the number of generations");
  checkNumber(c.evaluationTime, evaluationTimeRule(), {}, "the evaluation time");
  c.bounds.validate();
  const GaitModels models;
  if (!models.contains(c.evaluation.gaitModel))
    throw Error("unknown gait model \"" + c.evaluation.gaitModel + "\" (known: " + models.namesText() + ")");
  c.bounds.checkFits(*models.find(c.evaluation.gaitModel));
  c.settings.validate();
}

struct EvolutionRun::RunState {
  std::unique_ptr<FolderLock> lock;  // held while this process owns the run folder
  fs::path folder;
  EvolutionConfig config;
  pagmo::algorithm algorithm;
  pagmo::population population;
  unsigned generation = 0;
  std::vector<GenerationRecord> log;
  double elapsedBefore = 0;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();

  double elapsed() const {
    return elapsedBefore + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  const GaitProblem& problem() const { return *population.get_problem().extract<GaitProblem>(); }

  GenerationRecord record() const {
    GenerationRecord r;
    r.generation = generation;
    r.evaluations = population.get_problem().get_fevals();
    const auto f = population.get_f();
    double sum = 0;
    r.best = -1e300;
    r.worst = 1e300;
    std::vector<double> speeds;
    for (const auto& v : f) {
      const double speed = -100.0 * v[0];
      r.best = std::max(r.best, speed);
      r.worst = std::min(r.worst, speed);
      sum += speed;
      speeds.push_back(speed);
    }
    r.mean = sum / static_cast<double>(f.size());
    std::sort(speeds.begin(), speeds.end());
    const std::size_t half = speeds.size() / 2;
    r.median = speeds.size() % 2 ? speeds[half] : (speeds[half - 1] + speeds[half]) / 2;
    r.elapsed = elapsed();
    return r;
  }

  void saveCheckpoint() const {
    std::ostringstream payload(std::ios::binary);
    {
      boost::archive::binary_oarchive archive(payload);
      std::vector<double> rows;
      for (const auto& r : log)
        rows.insert(rows.end(), {static_cast<double>(r.generation), static_cast<double>(r.evaluations), r.best, r.mean,
                                 r.worst, r.elapsed, r.median});
      const double elapsedNow = log.empty() ? elapsedBefore : log.back().elapsed;
      archive << generation << elapsedNow << rows << algorithm << population;
    }
    const std::string body = payload.str();
    writeFileAtomically(folder / kCheckpointFile, std::string(kCheckpointMagic) + " " + std::to_string(body.size()) +
                                                      " " + fnv1a(body) + "\n" + body);
  }

  void loadCheckpoint() {
    const fs::path file = folder / kCheckpointFile;
    if (!fs::exists(file))
      throw Error({file.string(), 0},
                  "no checkpoint: the run stopped before its first generation was evaluated "
                  "(start again with --force)");
    const std::string text = readFileBytes(file);
    const size_t newline = text.find('\n');
    std::istringstream header(text.substr(0, newline == std::string::npos ? 0 : newline));
    std::string magic, hash;
    size_t size = 0;
    header >> magic >> size >> hash;
    const std::string body = newline == std::string::npos ? "" : text.substr(newline + 1);
    if (magic != kCheckpointMagic && magic != kCheckpointMagicWithoutMedians)
      throw Error({file.string(), 1}, "not a hormodular checkpoint");
    const std::size_t columns = magic == kCheckpointMagic ? 7 : 6;
    if (body.size() != size || fnv1a(body) != hash)
      throw Error({file.string(), 0}, "the checkpoint is torn or corrupt (size or checksum does not match)");
    try {
      std::istringstream in(body, std::ios::binary);
      boost::archive::binary_iarchive archive(in);
      std::vector<double> rows;
      archive >> generation >> elapsedBefore >> rows >> algorithm >> population;
      log.clear();
      for (size_t i = 0; i + columns <= rows.size(); i += columns)
        log.push_back({static_cast<unsigned>(rows[i]), static_cast<unsigned long>(rows[i + 1]), rows[i + 2],
                       rows[i + 3], rows[i + 4], columns == 7 ? rows[i + 6] : std::nan(""), rows[i + 5]});
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw Error({file.string(), 0}, std::string("cannot read the checkpoint: ") + e.what());
    }
  }

  void writeOutputs() const {
    std::ostringstream csv;
    // The median after the worst, so that readers of round 3's columns by position still work.
    csv << "generation,evaluations,best_cm_s,mean_cm_s,worst_cm_s,median_cm_s,elapsed_s\n";
    for (const auto& r : log)
      csv << r.generation << ',' << r.evaluations << ',' << formatNumber(r.best) << ',' << formatNumber(r.mean) << ','
          << formatNumber(r.worst) << ',' << (std::isnan(r.median) ? "" : formatNumber(r.median)) << ','
          << formatNumber(r.elapsed) << "\n";
    writeFileAtomically(folder / "log.csv", csv.str());

    const Genotype best = problem().moduleGenotype(population.champion_x());
    writeGenotype(best, folder / "best.genotype");
    nlohmann::ordered_json summary;
    summary["robot"] = problem().robot()->name();
    summary["algorithm"] = config.algorithm;
    summary["seed"] = config.seed;
    summary["population"] = config.population;
    summary["generations"] = generation;
    summary["generations_planned"] = config.generations;
    summary["evaluations"] = population.get_problem().get_fevals();
    summary["eval_time_s"] = config.evaluationTime;
    summary["bounds"] = config.bounds.toString();
    summary["best_speed_cm_s"] = -100.0 * population.champion_f()[0];
    summary["generation0_best_cm_s"] = log.empty() ? 0.0 : log.front().best;
    summary["wall_time_s"] = log.empty() ? 0.0 : log.back().elapsed;
    summary["best_genotype"] = "best.genotype";
    summary["protocol"] = protocolName(config.protocol);
    summary["gait_model"] = config.evaluation.gaitModel;
    summary["evaluation"] = config.evaluation.closedLoop() ? "hormone controller" : "open loop";
    // The protocol keyed this robot and the folder was checked when the run was made: a gait table
    // that cannot be written now (a full disk) is an error, never a note.
    KeyedGait keyed = keyGenotype(problem().robot(), best, config.protocol);
    keyed.model = problem().gaitModel();
    writeKeyedGait(keyed, folder, GaitFolderKind::Run);
    const auto gaitFiles = gaitOutputs();
    if (!keyed.protocol.usesIndex()) {
      summary["configuration_id"] = keyed.configuration;
    } else {
      summary["configuration"] = signatureText(keyed.configuration);
      summary["gait_index"] = kTreeIndexFile;
    }
    summary["gait_table"] = gaitFiles.at(keyed.protocol.usesIndex() ? 1 : 0).filename().string();
    writeFileAtomically(folder / "summary.json", summary.dump(2) + "\n");
  }

  // The gait files this run writes (its index first for the tree protocol, the table then).
  std::vector<fs::path> gaitOutputs() const {
    KeyedGait keyed = keyedConfiguration(problem().robot(), config.protocol);
    keyed.model = problem().gaitModel();
    return keyedGaitOutputs(keyed, folder);
  }

  void finishGeneration() {
    log.push_back(record());
    writeOutputs();
    saveCheckpoint();
  }
};

EvolutionRun::EvolutionRun(std::unique_ptr<RunState> state) : state_(std::move(state)) {}
EvolutionRun::EvolutionRun(EvolutionRun&&) noexcept = default;
EvolutionRun::~EvolutionRun() = default;

EvolutionRun EvolutionRun::create(const fs::path& folder, const fs::path& robotFile, const EvolutionConfig& given,
                                  bool force, const pagmo::bfe& evaluator) {
  EvolutionConfig config = given;
  config.evaluation.transport.seed = config.seed;
  validateEvolutionConfig(config);
  const std::string robotXml = readTextFile(robotFile);
  const LoadedRobot loaded = parseRobotXml(robotXml, robotFile.string(), robotFile.parent_path());
  // Everything that can refuse the run is checked before anything is written: a refused run leaves
  // the folder as it found it (the protocol's keys first, before the folder is even made).
  KeyedGait keyed = keyedConfiguration(loaded.robot, config.protocol);
  keyed.model = GaitModels().find(config.evaluation.gaitModel);
  auto state = std::make_unique<RunState>();
  std::error_code ec;
  if (fs::exists(fs::symlink_status(folder, ec)) && !fs::is_directory(folder, ec))
    throw Error({folder.string(), 0}, "exists and is not a folder");
  const std::vector<fs::path> made = missingFolders(folder);
  fs::create_directories(folder, ec);
  if (ec) throw Error({folder.string(), 0}, "cannot make the run folder: " + ec.message());
  std::vector<fs::path> earlier;
  std::optional<GaitProblem> problem;
  try {
    state->lock = std::make_unique<FolderLock>(folder);
    if (fs::exists(folder / kRunFile) || fs::exists(folder / kCheckpointFile)) {
      if (!force)
        throw Error({folder.string(), 0}, "this folder already holds an evolution run: continue it with --resume " +
                                              folder.string() + ", or start over with --force");
      earlier = runOutputs(folder);
    } else {
      for (const auto& entry : fs::directory_iterator(folder))
        if (entry.path().filename() != FolderLock::kFileName)
          throw Error({folder.string(), 0}, "is not empty and holds no evolution run (" +
                                                entry.path().filename().string() +
                                                "); a new run needs a new or empty folder");
    }
    checkGaitFilesFree(keyed, folder, earlier);
    problem.emplace(robotXml, (folder / "robot.xml").string(), config.settings, config.bounds, config.evaluationTime,
                    config.protocol, config.evaluation);
  } catch (...) {
    if (state->lock) state->lock->removeIfCreated();
    for (const auto& f : made) fs::remove(f, ec);  // only an empty folder: the ones made just now
    throw;
  }
  for (const auto& file : earlier) fs::remove(file);
  writeFileAtomically(folder / "robot.xml", robotXml);
  writeFileAtomically(folder / "settings.json", settingsToJson(config.settings));
  writeFileAtomically(folder / kRunFile, configToJson(config, *loaded.robot).dump(2) + "\n");

  state->folder = folder;
  state->config = config;
  state->algorithm = makeAlgorithm(config, evaluator);
  state->population = pagmo::population(pagmo::problem(*problem), evaluator, config.population, config.seed);
  state->generation = 0;
  state->finishGeneration();
  return EvolutionRun(std::move(state));
}

namespace {
EvolutionConfig readRunConfig(const fs::path& folder) {
  const fs::path file = folder / kRunFile;
  if (!fs::exists(file)) throw Error({folder.string(), 0}, "not an evolution run folder (no run.json)");
  EvolutionConfig c;
  const std::string what = "cannot read the run description: ";
  const auto j = parseJson(readTextFile(file), file.string());
  if (!j.is_object()) throw Error({file.string(), 0}, what + "not a JSON object");
  auto text = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_string())
      throw Error({file.string(), 0}, what + "\"" + key + "\" must be a string");
    return j[key].get<std::string>();
  };
  auto number = [&](const char* key, const NumberRule& rule) {
    if (!j.contains(key) || !j[key].is_number())
      throw Error({file.string(), 0}, what + "\"" + key + "\" must be " + rule.describe());
    const double value = j[key].get<double>();
    checkNumber(value, rule, {file.string(), 0}, std::string("\"") + key + "\"");
    return value;
  };
  if (text("format") != "hormodular-evolution-1") throw Error({file.string(), 0}, "unknown run format");
  c.algorithm = text("algorithm");
  c.population = static_cast<unsigned>(number("population", populationRule()));
  c.generations = static_cast<unsigned>(number("generations", generationsRule()));
  c.evaluationTime = number("eval_time_s", evaluationTimeRule());
  c.seed = static_cast<unsigned>(number("seed", seedRule()));
  try {
    c.bounds = GenotypeBounds::parse(text("bounds"));
  } catch (const Error& e) {
    throw Error({file.string(), 0}, "\"bounds\": " + e.message());
  }
  // Round 1 runs have no protocol: they were made for the thesis protocol.
  const std::string protocol = j.contains("protocol") ? text("protocol") : "thesis";
  const auto parsed = parseProtocol(protocol);
  if (!parsed)
    throw Error({file.string(), 0}, what + "unknown \"protocol\" \"" + protocol + "\" (" + protocolNamesText() + ")");
  c.protocol = *parsed;
  if (j.contains("gait_model")) {
    c.evaluation.gaitModel = text("gait_model");
    if (!GaitModels().contains(c.evaluation.gaitModel))
      throw Error({file.string(), 0}, what + "unknown \"gait_model\" \"" + c.evaluation.gaitModel + "\" (" +
                                          GaitModels().namesText() + ")");
  }
  if (j.contains("terrains")) {
    const auto& terrains = j["terrains"];
    if (!terrains.is_array() || terrains.empty())
      throw Error({file.string(), 0}, what + "\"terrains\" must be a list of terrain specs");
    for (const auto& spec : terrains) {
      if (!spec.is_string()) throw Error({file.string(), 0}, what + "\"terrains\" must be a list of terrain specs");
      c.evaluation.terrains.push_back(parseTerrain(spec.get<std::string>(), file.string() + ": \"terrains\""));
    }
    try {
      c.evaluation.aggregateMin = parseAggregate(text("aggregate"), c.evaluation.terrains.size(), "\"aggregate\"");
    } catch (const Error& e) {
      throw Error({file.string(), 0}, what + e.message());
    }
  }
  if (j.contains("transport")) {
    const auto& t = j["transport"];
    auto field = [&](const char* key, const NumberRule& rule) {
      if (!t.is_object() || !t.contains(key) || !t[key].is_number())
        throw Error({file.string(), 0}, what + "\"transport\": \"" + key + "\" must be " + rule.describe());
      const double value = t[key].get<double>();
      checkNumber(value, rule, {file.string(), 0}, std::string("\"transport\": \"") + key + "\"");
      return value;
    };
    auto& transport = c.evaluation.transport;
    transport.loss = field("loss", NumberRule::between(0, 1));
    transport.duplicate = field("duplicate", NumberRule::between(0, 1));
    transport.latencyMs = field("latency_ms", NumberRule::between(0, 10000, " ms"));
    transport.driftPpm = field("drift_ppm", NumberRule::between(0, kMaxClockPpm, " ppm"));
    transport.commPeriod = field("comm_period_s", NumberRule::positive(3600, " s"));
    if (!t.contains("random_phase") || !t["random_phase"].is_boolean())
      throw Error({file.string(), 0}, what + "\"transport\": \"random_phase\" must be true or false");
    transport.randomPhase = t["random_phase"].get<bool>();
  }
  c.evaluation.transport.seed = c.seed;
  c.settings = readSettingsFile(folder / "settings.json");
  return c;
}

// run.json, robot.xml, settings.json and the checkpoint must describe the same run: an edited or
// mixed-up folder is refused rather than continued with mixed data.
void checkCheckpointMatches(const EvolutionConfig& config, const pagmo::population& population,
                            const pagmo::algorithm& algorithm, unsigned generation, const fs::path& folder,
                            const std::string& robotXml, const RobotDescription& robot) {
  const fs::path runFile = folder / kRunFile;
  const fs::path checkpoint = folder / kCheckpointFile;
  const auto j = parseJson(readTextFile(runFile), runFile.string());
  if (!j.is_object() || !j.contains("robot") || j["robot"] != robot.name() || !j.contains("modules") ||
      j["modules"] != robot.moduleCount())
    throw Error({runFile.string(), 0}, "names another robot than robot.xml (" + robot.name() + ", " +
                                           std::to_string(robot.moduleCount()) +
                                           " modules); the folder was edited or mixed up");
  const GaitProblem& problem = *population.get_problem().extract<GaitProblem>();
  auto mismatch = [&](const std::string& what) {
    return Error({checkpoint.string(), 0}, "belongs to another run: its " + what +
                                               " differs from this folder's; the folder was edited or mixed up "
                                               "(start over with --force)");
  };
  if (problem.robotXml() != robotXml) throw mismatch("robot (robot.xml)");
  if (problem.protocol() != config.protocol) throw mismatch("protocol (run.json protocol)");
  if (population.get_seed() != config.seed) throw mismatch("seed (run.json seed)");
  if (problem.evaluationTime() != config.evaluationTime) throw mismatch("evaluation time (run.json eval_time_s)");
  if (problem.bounds() != config.bounds) throw mismatch("gene bounds (run.json bounds)");
  const EvaluationSetup& saved = problem.evaluation();
  if (saved.terrains != config.evaluation.terrains || saved.aggregateMin != config.evaluation.aggregateMin)
    throw mismatch("ground (run.json terrains and aggregate, or a heightmap file they name)");
  if (!(saved == config.evaluation)) throw mismatch("gait model or transport (run.json)");
  if (problem.settings() != config.settings) throw mismatch("simulation settings (settings.json)");
  if (population.size() != config.population) throw mismatch("population size (run.json population)");
  if (algorithm.get_name() != makeAlgorithm(config, pagmo::bfe{}).get_name())
    throw mismatch("algorithm (run.json algorithm)");
  if (generation > config.generations) throw mismatch("generation count (run.json generations)");
}
}  // namespace

GaitProblem EvolutionRun::problemOf(const fs::path& folder) {
  const EvolutionConfig c = readRunConfig(folder);
  return GaitProblem(readTextFile(folder / "robot.xml"), (folder / "robot.xml").string(), c.settings, c.bounds,
                     c.evaluationTime, c.protocol, c.evaluation);
}

EvolutionRun EvolutionRun::resume(const fs::path& folder, const pagmo::bfe& evaluator,
                                  const std::optional<fs::path>& robotFile) {
  auto state = std::make_unique<RunState>();
  if (!fs::exists(folder / kRunFile)) throw Error({folder.string(), 0}, "not an evolution run folder (no run.json)");
  state->lock = std::make_unique<FolderLock>(folder);
  try {
    state->folder = folder;
    state->config = readRunConfig(folder);
    validateEvolutionConfig(state->config);
    const fs::path robotCopy = folder / "robot.xml";
    const std::string robotXml = readTextFile(robotCopy);
    const auto original = parseRobotXml(robotXml, robotCopy.string(), folder).robot;
    if (robotFile) {
      const auto given = loadRobotFile(*robotFile).robot;
      if (robotFingerprint(*given) != robotFingerprint(*original))
        throw Error({robotFile->string(), 0},
                    "this run in " + folder.string() + " was made for another robot (" + original->name() + ")");
    }
    state->loadCheckpoint();
    checkCheckpointMatches(state->config, state->population, state->algorithm, state->generation, folder, robotXml,
                           *original);
  } catch (...) {
    state->lock->removeIfCreated();
    throw;
  }
  attachEvaluator(state->algorithm, evaluator);
  return EvolutionRun(std::move(state));
}

void EvolutionRun::run(const std::function<void(const GenerationRecord&)>& onGeneration) {
  RunState& s = *state_;
  while (s.generation < s.config.generations) {
    s.population = s.algorithm.evolve(s.population);
    ++s.generation;
    s.finishGeneration();
    if (onGeneration) onGeneration(s.log.back());
  }
}

const EvolutionConfig& EvolutionRun::config() const {
  return state_->config;
}
const std::vector<GenerationRecord>& EvolutionRun::log() const {
  return state_->log;
}
unsigned EvolutionRun::generation() const {
  return state_->generation;
}
const GaitProblem& EvolutionRun::problem() const {
  return state_->problem();
}
Genotype EvolutionRun::best() const {
  return problem().moduleGenotype(state_->population.champion_x());
}
double EvolutionRun::bestSpeed() const {
  return -state_->population.champion_f()[0];
}
const fs::path& EvolutionRun::folder() const {
  return state_->folder;
}
std::vector<std::string> EvolutionRun::outputs() const {
  std::vector<std::string> files{"log.csv", "best.genotype"};
  for (const auto& file : state_->gaitOutputs()) files.push_back(file.filename().string());
  files.insert(files.end(), {"summary.json", kCheckpointFile});
  return files;
}

}  // namespace hormodular
