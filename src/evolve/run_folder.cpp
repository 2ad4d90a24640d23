// SPDX-License-Identifier: GPL-3.0-or-later
#include "evolve/run_folder.hpp"

#include <algorithm>
#include <boost/archive/binary_iarchive.hpp>
#include <boost/archive/binary_oarchive.hpp>
#include <boost/serialization/vector.hpp>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "hormodular/evolve/algorithms.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/numbers.hpp"
#include "util/json_input.hpp"

namespace hormodular {

namespace fs = std::filesystem;

namespace {

// A text header (magic, payload size, checksum) and a Boost binary archive: binary because some
// algorithms' state (pagmo's cmaes) holds values, NaN among them, that a text archive cannot read back.
// 4: a generation's row holds the front's size and hypervolume too (several objectives); 3 the
// median; 2 (round 3) is read with the medians unknown.
constexpr const char* kCheckpointMagic = "hormodular-checkpoint-4";
constexpr const char* kCheckpointMagicWithoutFronts = "hormodular-checkpoint-3";
constexpr const char* kCheckpointMagicWithoutMedians = "hormodular-checkpoint-2";

std::string fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  std::ostringstream out;
  out << std::hex << std::setw(16) << std::setfill('0') << h;
  return out.str();
}

// The files every run writes into its folder, whatever its protocol.
constexpr const char* kRunFiles[] = {kRunFile,       kCheckpointFile, "log.csv",       "best.genotype",
                                     "summary.json", "robot.xml",     "settings.json", "fitness.png",
                                     "best.mp4",     "front.csv",     "front.png"};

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

bool contains(const std::vector<fs::path>& files, const fs::path& file) {
  return std::find(files.begin(), files.end(), file) != files.end();
}

}  // namespace

nlohmann::json configToJson(const EvolutionConfig& c, const RobotDescription& robot) {
  nlohmann::json j = {{"format", "hormodular-evolution-1"}, {"robot", robot.name()},
                      {"modules", robot.moduleCount()},     {"algorithm", c.algorithm},
                      {"population", c.population},         {"generations", c.generations},
                      {"eval_time_s", c.evaluationTime},    {"seed", c.seed},
                      {"bounds", c.bounds.toString()},      {"protocol", protocolName(c.protocol)}};
  // Written only when they differ from round 2's runs (the sinusoid, open loop), which have none.
  if (c.evaluation.gaitModel != kDefaultGaitModelName) j["gait_model"] = c.evaluation.gaitModel;
  if (!c.evaluation.fitness.isDefault()) j["fitness"] = fitnessSpec(c.evaluation.fitness);
  if (!c.evaluation.objectives.empty()) j["objectives"] = objectivesSpec(c.evaluation.objectives);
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

// The gait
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
    // The gait model's record is the run's own when it names the model run.json says the run was
    // for (round 2's sinusoid runs wrote none).
    const std::string model = run.contains("gait_model") ? run.at("gait_model").get<std::string>() : "";
    if (!model.empty() && model != kDefaultGaitModelName && gaitFolderModel(folder) == model)
      files.push_back(folder / kGaitModelFile);
  } catch (const std::exception&) {
    // An unreadable run.json or robot.xml, or a protocol that never keyed the robot: the gait
    // files stay, and a new run that would write over one of them is refused (checkGaitFilesFree).
  }
  return files;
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
  // A gait-model record that stays names the model of the tables beside it: one for another model
  // would refuse the new run's tables once the old ones were gone.
  const fs::path record = folder / kGaitModelFile;
  if (present(record))
    if (const std::string recorded = gaitFolderModel(folder); recorded != keyed.model->name())
      throw refuse(record, "it says this folder holds " + recorded + " gait tables, this run writes " +
                               keyed.model->name() + " ones,");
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

namespace {

// OutputFile's temporary beside `name`: "." + name + ".part-" + PID + "-" + counter + extension.
bool isTemporaryOf(const std::string& file, const std::string& name) {
  const std::string prefix = "." + name + ".part-";
  if (!file.starts_with(prefix)) return false;
  const std::string rest = file.substr(prefix.size());
  const std::string extension = fs::path(name).extension().string();
  if (!rest.ends_with(extension)) return false;
  const std::string numbers = rest.substr(0, rest.size() - extension.size());
  const std::size_t dash = numbers.find('-');
  auto digits = [](const std::string& t) {
    return !t.empty() && std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  return dash != std::string::npos && digits(numbers.substr(0, dash)) && digits(numbers.substr(dash + 1));
}

bool isTemporaryOfAny(const std::string& file, const std::vector<std::string>& names) {
  return std::any_of(names.begin(), names.end(), [&](const std::string& name) { return isTemporaryOf(file, name); });
}

}  // namespace

void removeStaleTemporaries(const fs::path& folder, const std::vector<std::string>& names) {
  std::error_code ec;
  std::vector<fs::path> stale;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (entry.is_regular_file(ec) && isTemporaryOfAny(entry.path().filename().string(), names))
      stale.push_back(entry.path());
  for (const auto& file : stale) fs::remove(file, ec);
}

std::vector<std::string> runFileNames(const KeyedGait& keyed) {
  std::vector<std::string> names(std::begin(kRunFiles), std::end(kRunFiles));
  for (const auto& file : keyedGaitOutputs(keyed, fs::path())) names.push_back(file.filename().string());
  return names;
}

void removeUnfinishedRunStart(const fs::path& folder, const KeyedGait& keyed) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return;
  const std::vector<std::string> names = runFileNames(keyed);
  std::vector<fs::path> ours;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string file = entry.path().filename().string();
    if (file == FolderLock::kFileName) continue;
    const bool regular = entry.is_regular_file(ec) && !entry.is_symlink(ec);
    if (!regular || (std::find(names.begin(), names.end(), file) == names.end() && !isTemporaryOfAny(file, names)))
      throw Error({entry.path().string(), 0},
                  "is in the folder of a run that never finished its first generation, and no run wrote it; "
                  "move it away to let the run start again");
    ours.push_back(entry.path());
  }
  for (const auto& file : ours) fs::remove(file);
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
    if (!gaitModels().contains(c.evaluation.gaitModel))
      throw Error({file.string(), 0}, what + "\"gait_model\": \"" + c.evaluation.gaitModel +
                                          "\" is not a gait model (known: " + gaitModels().namesText() + ")");
  }
  if (j.contains("fitness")) {
    try {
      c.evaluation.fitness = parseFitness(text("fitness"), "\"fitness\"");
    } catch (const Error& e) {
      throw Error({file.string(), 0}, what + e.message());
    }
  }
  if (j.contains("objectives")) {
    try {
      c.evaluation.objectives = parseObjectives(text("objectives"), "\"objectives\"");
    } catch (const Error& e) {
      throw Error({file.string(), 0}, what + e.message());
    }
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

void writeCheckpoint(const fs::path& folder, const Checkpoint& c) {
  std::ostringstream payload(std::ios::binary);
  {
    boost::archive::binary_oarchive archive(payload);
    std::vector<double> rows;
    for (const auto& r : c.log)
      rows.insert(rows.end(), {static_cast<double>(r.generation), static_cast<double>(r.evaluations), r.best, r.mean,
                               r.worst, r.elapsed, r.median, static_cast<double>(r.frontSize), r.hypervolume});
    archive << c.generation << c.elapsed << rows << c.algorithm << c.population;
  }
  writeFramedFile(folder / kCheckpointFile, kCheckpointMagic, payload.str());
}

void writeFramedFile(const fs::path& file, const std::string& magic, const std::string& payload) {
  writeFileAtomically(file, magic + " " + std::to_string(payload.size()) + " " + fnv1a(payload) + "\n" + payload);
}

std::string readFramedFile(const fs::path& file, const std::vector<std::string>& magics, const std::string& what,
                           std::string* magic) {
  const std::string text = readFileBytes(file);
  const size_t newline = text.find('\n');
  std::istringstream header(text.substr(0, newline == std::string::npos ? 0 : newline));
  std::string found, hash;
  size_t size = 0;
  header >> found >> size >> hash;
  const std::string body = newline == std::string::npos ? "" : text.substr(newline + 1);
  if (std::find(magics.begin(), magics.end(), found) == magics.end()) throw Error({file.string(), 1}, "not " + what);
  if (body.size() != size || fnv1a(body) != hash)
    throw Error({file.string(), 0}, "the checkpoint is torn or corrupt (size or checksum does not match)");
  if (magic) *magic = found;
  return body;
}

Checkpoint readCheckpoint(const fs::path& folder) {
  const fs::path file = folder / kCheckpointFile;
  if (!fs::exists(file))
    throw Error({file.string(), 0},
                "no checkpoint: the run stopped before its first generation was evaluated "
                "(start again with --force)");
  std::string magic;
  const std::string body =
      readFramedFile(file, {kCheckpointMagic, kCheckpointMagicWithoutFronts, kCheckpointMagicWithoutMedians},
                     "a hormodular checkpoint", &magic);
  const std::size_t columns = magic == kCheckpointMagic ? 9 : magic == kCheckpointMagicWithoutFronts ? 7 : 6;
  Checkpoint c;
  try {
    std::istringstream in(body, std::ios::binary);
    boost::archive::binary_iarchive archive(in);
    std::vector<double> rows;
    archive >> c.generation >> c.elapsed >> rows >> c.algorithm >> c.population;
    for (size_t i = 0; i + columns <= rows.size(); i += columns) {
      GenerationRecord r{static_cast<unsigned>(rows[i]),
                         static_cast<unsigned long>(rows[i + 1]),
                         rows[i + 2],
                         rows[i + 3],
                         rows[i + 4],
                         columns >= 7 ? rows[i + 6] : std::nan(""),
                         rows[i + 5]};
      if (columns == 9) {
        r.frontSize = static_cast<unsigned>(rows[i + 7]);
        r.hypervolume = rows[i + 8];
      }
      c.log.push_back(r);
    }
  } catch (const std::exception& e) {
    throw Error({file.string(), 0}, std::string("cannot read the checkpoint: ") + e.what());
  }
  return c;
}

}  // namespace hormodular
