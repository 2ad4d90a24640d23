// SPDX-License-Identifier: GPL-3.0-or-later
#include "study/study_definition.hpp"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "app/run_request.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/gait/gait_model.hpp"
#include "hormodular/hormones/protocols.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/sim/terrain.hpp"
#include "hormodular/topology/body_variation.hpp"
#include "hormodular/topology/module_overlap.hpp"
#include "hormodular/topology/robot_description.hpp"
#include "util/json_input.hpp"

namespace hormodular::study {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// What a study file may hold, and where each key belongs.
const std::set<std::string> kTopKeys = {"name",     "robots", "bodies", "gait_models",
                                        "terrains", "seeds",  "evolve", "options"};
const std::set<std::string> kEvolveKeys = {"population", "generations", "eval_time", "algorithm",
                                           "bounds",     "fitness",     "objectives"};
const std::set<std::string> kOptionKeys = {"protocol", "physics", "settings"};
const std::set<std::string> kRobotKeys = {"file", "bounds"};
// A body cell's keys: evolve-body's options as Python spells them (--inner-budget: inner_budget).
const std::set<std::string> kBodyKeys = {
    "name",        "modules",   "bodies",    "population",      "batch",        "algorithm",        "inheritance",
    "descriptors", "crossover", "max_depth", "inner_algorithm", "inner_budget", "inner_population", "eval_time",
    "gait_model",  "fitness"};

class StudyReader {
 public:
  explicit StudyReader(fs::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw Error({file_.string(), 0}, "\"" + key + "\": " + problem);
  }

  void checkKeys(const json& object, const std::set<std::string>& known, const std::string& where) const {
    for (const auto& [key, value] : object.items())
      if (!known.count(key)) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        fail(where.empty() ? key : where + "." + key, "unknown key (a study file holds " + list + ")");
      }
  }

  std::string text(const json& value, const std::string& key) const {
    if (!value.is_string() || value.get<std::string>().empty()) fail(key, "must be a non-empty string");
    return value.get<std::string>();
  }

  double number(const json& value, const std::string& key, const NumberRule& rule) const {
    if (!value.is_number()) fail(key, "must be " + rule.describe());
    const double v = value.get<double>();
    checkNumber(v, rule, {file_.string(), 0}, "\"" + key + "\"");
    return v;
  }

  std::vector<std::string> texts(const json& object, const std::string& key,
                                 const std::vector<std::string>& fallback) const {
    if (!object.contains(key)) return fallback;
    const json& list = object[key];
    if (!list.is_array() || list.empty()) fail(key, "must be a non-empty list of strings");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < list.size(); ++i) {
      out.push_back(text(list[i], key + "[" + std::to_string(i) + "]"));
      for (std::size_t j = 0; j + 1 < out.size(); ++j)
        if (out[j] == out.back()) fail(key, "\"" + out.back() + "\" is listed twice");
    }
    return out;
  }

  fs::path relative(const std::string& path) const {
    const fs::path p(path);
    return p.is_absolute() ? p : file_.parent_path() / p;
  }

  const fs::path& file() const { return file_; }

 private:
  fs::path file_;
};

// A terrain spec's heightmap file is relative to the study file, as every path in it.
std::string resolveTerrainFile(const std::string& spec, const StudyReader& reader) {
  const std::string prefix = "heightmap:";
  if (spec.rfind(prefix, 0) != 0) return spec;
  const std::size_t end = spec.find(':', prefix.size());
  const std::string path =
      spec.substr(prefix.size(), end == std::string::npos ? std::string::npos : end - prefix.size());
  if (path.empty() || fs::path(path).is_absolute()) return spec;
  return prefix + reader.relative(path).string() + (end == std::string::npos ? "" : spec.substr(end));
}

std::string fnv1a(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(h));
  return buffer;
}

// A list key's entries, refused when there are more than `most` (before any is looked at).
const json& boundedList(const StudyReader& reader, const json& list, const std::string& key, std::size_t most,
                        const std::string& what) {
  if (list.is_array() && list.size() > most)
    reader.fail(key, std::to_string(list.size()) + " " + what + " is more than a study runs (at most " +
                         std::to_string(most) + ")");
  return list;
}

}  // namespace

std::string folderNameOf(const std::string& text) {
  std::string out;
  for (const char c : text)
    out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_') ? c : '-';
  for (char& c : out) {
    if (c != '.') break;
    c = '-';
  }
  return out;
}

namespace {

// A study compares cells on a score where higher is better: a cost of transport is an objective
// of `evolve --objectives`, not a study's fitness.
Fitness studyFitness(const StudyReader& reader, const std::string& spec, const std::string& key) {
  Fitness fitness;
  try {
    fitness = parseFitness(spec, "\"" + key + "\"");
  } catch (const Error& e) {
    throw Error({reader.file().string(), 0}, e.message());
  }
  if (fitness.definition().lowerIsBetter())
    reader.fail(key, spec + " is lower-is-better; a study compares cells on a score where higher is better");
  return fitness;
}

// The "evolve" keys into c; returns the study's bounds ("" for the default).
std::string readEvolveKeys(const StudyReader& reader, const json& j, EvolutionConfig& c) {
  const json evolve = j.value("evolve", json::object());
  if (!evolve.is_object()) reader.fail("evolve", "must be an object");
  reader.checkKeys(evolve, kEvolveKeys, "evolve");
  if (evolve.contains("population"))
    c.population = static_cast<unsigned>(reader.number(evolve["population"], "evolve.population", populationRule()));
  if (evolve.contains("generations"))
    c.generations =
        static_cast<unsigned>(reader.number(evolve["generations"], "evolve.generations", generationsRule()));
  if (evolve.contains("eval_time"))
    c.evaluationTime = reader.number(evolve["eval_time"], "evolve.eval_time", evaluationTimeRule());
  if (evolve.contains("algorithm")) c.algorithm = reader.text(evolve["algorithm"], "evolve.algorithm");
  if (evolve.contains("fitness"))
    c.evaluation.fitness = studyFitness(reader, reader.text(evolve["fitness"], "evolve.fitness"), "evolve.fitness");
  if (evolve.contains("objectives")) {
    if (evolve.contains("fitness"))
      reader.fail("evolve.objectives", "give it or \"evolve.fitness\", not both (the objectives name every measure)");
    const json& list = evolve["objectives"];
    std::string text;
    if (list.is_string()) {
      text = list.get<std::string>();
    } else if (list.is_array() && std::all_of(list.begin(), list.end(), [](const json& o) { return o.is_string(); })) {
      for (const auto& o : list) text += (text.empty() ? "" : ",") + o.get<std::string>();
    } else {
      reader.fail("evolve.objectives", "must be a list of fitness specs, e.g. [\"speed\", \"cost-of-transport\"]");
    }
    try {
      c.evaluation.objectives = parseObjectives(text, "\"evolve.objectives\"");
    } catch (const Error& e) {
      throw Error({reader.file().string(), 0}, e.message());
    }
    if (!evolve.contains("algorithm")) c.algorithm = "nsga2";
  }
  const std::string bounds = evolve.contains("bounds") ? reader.text(evolve["bounds"], "evolve.bounds") : "";
  try {
    if (!bounds.empty()) GenotypeBounds::parse(bounds);
  } catch (const Error& e) {
    reader.fail("evolve.bounds", e.message());
  }
  return bounds;
}

// The "options" keys into c; returns the settings file named ("" for none), read later.
std::string readOptionKeys(const StudyReader& reader, const json& j, EvolutionConfig& c) {
  const json options = j.value("options", json::object());
  if (!options.is_object()) reader.fail("options", "must be an object");
  reader.checkKeys(options, kOptionKeys, "options");
  const std::string protocol =
      options.contains("protocol") ? reader.text(options["protocol"], "options.protocol") : "tree";
  const auto parsed = parseProtocol(protocol);
  if (!parsed) reader.fail("options.protocol", "\"" + protocol + "\" is not a protocol (" + protocolNamesText() + ")");
  c.protocol = *parsed;
  const std::string physics =
      options.contains("physics") ? reader.text(options["physics"], "options.physics") : "default";
  const auto preset = physicsPreset(physics);
  if (!preset) {
    std::string names;
    for (const auto& n : physicsPresetNames()) names += (names.empty() ? "" : ", ") + n;
    reader.fail("options.physics", "\"" + physics + "\" is not a physics preset (" + names + ")");
  }
  c.settings = *preset;
  const std::string settingsFile =
      options.contains("settings") ? reader.text(options["settings"], "options.settings") : "";
  return settingsFile;
}

// The "bodies" cells; each checked whole (bodies::BodyEvolutionConfig::validate), no file read.
std::vector<StudyBodyCell> readBodyKeys(const StudyReader& reader, const json& j) {
  std::vector<StudyBodyCell> out;
  if (!j.contains("bodies")) return out;
  const json& list = boundedList(reader, j["bodies"], "bodies", kMaxBodyCells, "body cells");
  if (!list.is_array()) reader.fail("bodies", "must be a list of body cells, each an object (docs/studies.md)");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string key = "bodies[" + std::to_string(i) + "]";
    const auto at = [&key](const std::string& k) { return key + "." + k; };
    const json& entry = list[i];
    if (!entry.is_object()) reader.fail(key, "must be an object: a body cell's name and evolve-body options");
    reader.checkKeys(entry, kBodyKeys, key);
    StudyBodyCell cell;
    if (!entry.contains("name")) reader.fail(at("name"), "missing: the cell's name (its runs: runs/bodies/NAME/SEED/)");
    cell.name = reader.text(entry["name"], at("name"));
    if (folderNameOf(cell.name) != cell.name)
      reader.fail(at("name"), "\"" + cell.name +
                                  "\" is not a folder name: letters, digits, '.', '-' and '_', not beginning with '.'");
    for (const auto& other : out)
      if (other.name == cell.name) reader.fail(at("name"), "two body cells are named " + cell.name);
    bodies::BodyEvolutionConfig& c = cell.config;
    const auto flagOf = [](std::string k) {
      std::replace(k.begin(), k.end(), '_', '-');
      return "--" + k;
    };
    for (const auto& [k, value] :
         std::initializer_list<std::pair<const char*, unsigned*>>{{"bodies", &c.bodies},
                                                                  {"population", &c.population},
                                                                  {"batch", &c.batch},
                                                                  {"inner_budget", &c.innerBudget},
                                                                  {"inner_population", &c.innerPopulation}})
      if (entry.contains(k))
        *value = static_cast<unsigned>(reader.number(entry[k], at(k), bodies::bodyNumberRule(flagOf(k))));
    if (entry.contains("max_depth"))
      c.limits.maxDepth =
          static_cast<int>(reader.number(entry["max_depth"], at("max_depth"), bodies::bodyNumberRule("--max-depth")));
    if (entry.contains("crossover"))
      c.crossover = reader.number(entry["crossover"], at("crossover"), bodies::bodyNumberRule("--crossover"));
    if (entry.contains("eval_time"))
      c.evaluationTime = reader.number(entry["eval_time"], at("eval_time"), evaluationTimeRule());
    if (entry.contains("modules")) {
      if (!entry["modules"].is_string())
        reader.fail(at("modules"), "must be a string, MIN:MAX or one count (\"4:11\")");
      try {
        parseModuleRange(entry["modules"].get<std::string>(), "\"" + at("modules") + "\"", c.limits);
      } catch (const Error& e) {
        throw Error({reader.file().string(), 0}, e.message());
      }
    }
    if (entry.contains("algorithm")) c.algorithm = reader.text(entry["algorithm"], at("algorithm"));
    if (entry.contains("inner_algorithm"))
      c.innerAlgorithm = reader.text(entry["inner_algorithm"], at("inner_algorithm"));
    if (entry.contains("gait_model")) c.gaitModel = reader.text(entry["gait_model"], at("gait_model"));
    if (entry.contains("fitness"))
      c.fitness = studyFitness(reader, reader.text(entry["fitness"], at("fitness")), at("fitness"));
    if (entry.contains("inheritance")) {
      const std::string inheritance = reader.text(entry["inheritance"], at("inheritance"));
      const auto lamarckian = bodies::parseInheritance(inheritance);
      if (!lamarckian)
        reader.fail(at("inheritance"), "\"" + inheritance + "\" is not one of " + bodies::kInheritanceWords);
      c.lamarckian = *lamarckian;
    }
    if (entry.contains("descriptors")) {
      const json& names = entry["descriptors"];
      if (!names.is_array()) reader.fail(at("descriptors"), "must be a list of two descriptor names");
      c.descriptors.clear();
      for (std::size_t d = 0; d < names.size(); ++d)
        c.descriptors.push_back(reader.text(names[d], at("descriptors") + "[" + std::to_string(d) + "]"));
    }
    try {
      c.validate(
          [&](const std::string& flag) { return "\"" + at(app::spelled(flag, app::OptionStyle::Python)) + "\""; });
    } catch (const Error& e) {
      throw Error({reader.file().string(), 0}, e.message());
    }
    out.push_back(std::move(cell));
  }
  return out;
}

std::vector<StudyRobot> readRobotKeys(const StudyReader& reader, const json& j, const std::string& bounds,
                                      bool bodyCells) {
  std::vector<StudyRobot> out;
  if (!j.contains("robots")) {
    if (bodyCells) return out;
    reader.fail("robots", "missing: a study needs at least one robot (or body cell, \"bodies\")");
  }
  const json& robots = boundedList(reader, j["robots"], "robots", kMaxRobots, "robots");
  if (bodyCells && robots.is_array() && robots.empty()) return out;
  if (!robots.is_array() || robots.empty()) reader.fail("robots", "must be a non-empty list of robot files");
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const std::string key = "robots[" + std::to_string(i) + "]";
    StudyRobot robot;
    robot.bounds = bounds;
    if (robots[i].is_object()) {
      reader.checkKeys(robots[i], kRobotKeys, key);
      if (!robots[i].contains("file")) reader.fail(key + ".file", "missing: the robot file");
      robot.given = reader.text(robots[i]["file"], key + ".file");
      if (robots[i].contains("bounds")) {
        robot.bounds = reader.text(robots[i]["bounds"], key + ".bounds");
        try {
          GenotypeBounds::parse(robot.bounds);
        } catch (const Error& e) {
          reader.fail(key + ".bounds", e.message());
        }
      }
    } else {
      robot.given = reader.text(robots[i], key);
    }
    robot.file = reader.relative(robot.given);
    robot.name = folderNameOf(robot.file.stem().string());
    out.push_back(std::move(robot));
  }
  return out;
}

// The gait models, terrains and seeds; at most kMaxRuns runs in all.
void readCellKeys(const StudyReader& reader, const json& j, StudyDefinition& d) {
  d.gaitModels = reader.texts(j, "gait_models", {kDefaultGaitModelName});
  const auto& models = gaitModels();
  for (const auto& model : d.gaitModels)
    if (!models.contains(model))
      reader.fail("gait_models", "\"" + model + "\" is not a gait model (known: " + models.namesText() + ")");
  if (j.contains("terrains")) boundedList(reader, j["terrains"], "terrains", kMaxTerrains, "terrains");
  d.terrains = reader.texts(j, "terrains", {"flat"});

  if (!j.contains("seeds")) reader.fail("seeds", "missing: every seed is one run of each cell");
  const json& seeds = boundedList(reader, j["seeds"], "seeds", kMaxSeeds, "seeds");
  if (!seeds.is_array() || seeds.empty()) reader.fail("seeds", "must be a non-empty list of whole numbers");
  std::set<unsigned> seen;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const auto seed = static_cast<unsigned>(reader.number(seeds[i], "seeds[" + std::to_string(i) + "]", seedRule()));
    if (!seen.insert(seed).second) reader.fail("seeds", "seed " + std::to_string(seed) + " is listed twice");
    d.seeds.push_back(seed);
  }
  const std::size_t runs =
      (d.robots.size() * d.gaitModels.size() * d.terrains.size() + d.bodyCells.size()) * d.seeds.size();
  if (runs > kMaxRuns) {
    const std::string grid = std::to_string(d.robots.size()) + " robots x " + std::to_string(d.gaitModels.size()) +
                             " gait models x " + std::to_string(d.terrains.size()) + " terrains";
    reader.fail(
        "seeds",
        (d.bodyCells.empty() ? grid : "(" + grid + " + " + std::to_string(d.bodyCells.size()) + " body cells)") +
            " x " + std::to_string(d.seeds.size()) + " seeds make " + std::to_string(runs) +
            " runs, more than a study runs (at most " + std::to_string(kMaxRuns) + ")");
  }
}

// One cell per robot, gait model and terrain, each with its own folder name.
void makeCells(const StudyReader& reader, StudyDefinition& d) {
  for (std::size_t r = 0; r < d.robots.size(); ++r)
    for (std::size_t o = 0; o < r; ++o)
      if (d.robots[o].name == d.robots[r].name)
        reader.fail("robots[" + std::to_string(r) + "]", "two robots are named " + d.robots[r].name + " (" +
                                                             d.robots[o].given + " and " + d.robots[r].given +
                                                             "): their cells would share a folder");
  // A body cell's name is its robot's in the report: it may not be a robot's.
  for (std::size_t b = 0; b < d.bodyCells.size(); ++b)
    for (std::size_t r = 0; r < d.robots.size(); ++r)
      if (d.bodyCells[b].name == d.robots[r].name)
        reader.fail("bodies[" + std::to_string(b) + "].name",
                    "\"" + d.robots[r].name + "\" names the cells of robots[" + std::to_string(r) + "] (" +
                        d.robots[r].given + ") too; give the body cell another name");
  // Robot and gait model names are unique: only two terrains can make one cell name.
  std::map<std::string, std::string> terrainOfName;
  for (const auto& terrain : d.robots.empty() ? std::vector<std::string>{} : d.terrains) {
    const auto [other, inserted] = terrainOfName.emplace(folderNameOf(terrain), terrain);
    if (!inserted)
      reader.fail("terrains", "two terrains make the same cell name " + d.robots.front().name + "/" +
                                  d.gaitModels.front() + "/" + other->first + " (\"" + other->second + "\" and \"" +
                                  terrain + "\")");
  }
  for (std::size_t r = 0; r < d.robots.size(); ++r)
    for (const auto& model : d.gaitModels)
      for (const auto& terrain : d.terrains) {
        StudyCell cell{d.robots[r].name + "/" + model + "/" + folderNameOf(terrain), r, model, terrain, std::nullopt};
        d.cells.push_back(cell);
      }
  for (std::size_t b = 0; b < d.bodyCells.size(); ++b)
    d.cells.push_back({"bodies/" + d.bodyCells[b].name, 0, d.bodyCells[b].config.gaitModel, "flat", b});
}

// Body evolution runs on evolve-body's physics and the tree protocol: a study with body cells
// compares its robots on the same, or is refused.
void checkBodyCellOptions(const StudyReader& reader, const json& j, const StudyDefinition& d) {
  if (d.bodyCells.empty()) return;
  const json options = j.value("options", json::object());
  const auto refuse = [&](const std::string& key) {
    reader.fail(key,
                "a study with body cells (\"bodies\") runs evolve-body's physics and the tree protocol for "
                "every cell, so that its cells compare; leave " +
                    key + " out");
  };
  if (options.contains("protocol") && options["protocol"] != "tree") refuse("options.protocol");
  if (options.contains("physics") && options["physics"] != "default") refuse("options.physics");
  if (options.contains("settings")) refuse("options.settings");
}

void readInputFiles(const StudyReader& reader, const fs::path& file, const std::string& settingsFile,
                    StudyDefinition& d) {
  if (!settingsFile.empty()) {
    const fs::path settings = reader.relative(settingsFile);
    d.base.settings = readSettingsFile(settings, d.base.settings);
    d.inputs.push_back({"options.settings", settingsFile, settings, fnv1a(readFileBytes(settings))});
  }
  for (std::size_t i = 0; i < d.robots.size(); ++i) {
    const std::string key = "robots[" + std::to_string(i) + "]";
    StudyRobot& robot = d.robots[i];
    try {
      robot.xml = readTextFile(robot.file);
      requireModulesApart(*parseRobotXml(robot.xml, robot.file.string(), robot.file.parent_path()).robot,
                          d.base.settings.module);
    } catch (const Error& e) {
      throw Error({file.string(), 0}, "\"" + key + "\": " + e.what());
    }
    d.inputs.push_back({key, robot.given, robot.file, fnv1a(robot.xml)});
  }
  for (std::size_t i = 0; i < d.terrains.size(); ++i) {
    const std::string key = "terrains[" + std::to_string(i) + "]";
    try {
      const Terrain terrain = parseTerrain(resolveTerrainFile(d.terrains[i], reader), "\"" + key + "\"");
      if (!terrain.file.empty())
        d.inputs.push_back({key, d.terrains[i], terrain.file, fnv1a(readFileBytes(terrain.file))});
    } catch (const Error& e) {
      throw Error({file.string(), 0}, e.what());
    }
  }
}

void validateCells(const fs::path& file, const StudyDefinition& d) {
  // A cell's configuration is its robot's and gait model's; the terrain was checked above.
  for (std::size_t c = 0; c < d.cells.size(); c += d.terrains.size()) {
    const StudyCell& cell = d.cells[c];
    if (cell.bodies) break;  // checked with their keys
    try {
      validateEvolutionConfig(d.configFor(cell, d.seeds.front()));
    } catch (const Error& e) {
      throw Error({file.string(), 0}, "cell " + cell.name + ": " + e.what());
    }
  }
}

}  // namespace

StudyDefinition readStudyFile(const fs::path& file) {
  const StudyReader reader(file);
  const json j = parseJson(readTextFile(file), file.string());
  if (!j.is_object()) throw Error({file.string(), 0}, "a study file is a JSON object (docs/studies.md)");
  reader.checkKeys(j, kTopKeys, "");
  StudyDefinition d;
  d.file = file;

  // First every key, cheaply: no file is read and nothing is expanded until all of them are right.
  if (!j.contains("name")) reader.fail("name", "missing: a study has a name");
  d.name = reader.text(j["name"], "name");
  const std::string bounds = readEvolveKeys(reader, j, d.base);
  const std::string settingsFile = readOptionKeys(reader, j, d.base);
  d.bodyCells = readBodyKeys(reader, j);
  if (!d.bodyCells.empty() && !d.base.evaluation.objectives.empty())
    reader.fail("evolve.objectives",
                "a study of several objectives compares its cells' fronts by hypervolume, and a "
                "body cell has one score: give body cells a study of their own");
  checkBodyCellOptions(reader, j, d);
  d.robots = readRobotKeys(reader, j, bounds, !d.bodyCells.empty());
  readCellKeys(reader, j, d);
  makeCells(reader, d);
  // Then the files the keys name, each read once and fingerprinted by its content.
  readInputFiles(reader, file, settingsFile, d);
  validateCells(file, d);
  return d;
}

EvolutionConfig StudyDefinition::configFor(const StudyCell& cell, unsigned seed) const {
  EvolutionConfig c = base;
  const StudyRobot& robot = robots.at(cell.robot);
  if (!robot.bounds.empty()) c.bounds = GenotypeBounds::parse(robot.bounds);
  c.evaluation.gaitModel = cell.gaitModel;
  const Terrain terrain = parseTerrain(resolveTerrainFile(cell.terrain, StudyReader(file)), "terrain");
  c.evaluation.terrains.clear();
  if (!terrain.flat()) c.evaluation.terrains.push_back(terrain);  // as `evolve` without --terrain
  c.seed = seed;
  c.evaluation.transport.seed = seed;
  return c;
}

bodies::BodyEvolutionConfig StudyDefinition::bodyConfigFor(const StudyCell& cell, unsigned seed) const {
  if (!cell.bodies) throw Error("cell " + cell.name + " is not a body cell");
  bodies::BodyEvolutionConfig c = bodyCells.at(*cell.bodies).config;
  c.seed = seed;
  return c;
}

std::vector<StudyDefinition::Run> StudyDefinition::runs() const {
  std::vector<Run> out;
  for (std::size_t c = 0; c < cells.size(); ++c)
    for (const unsigned seed : seeds) out.push_back({c, seed});
  return out;
}

GaitProblem StudyDefinition::problemOfRun(std::size_t index) const {
  if (index >= cells.size() * seeds.size()) throw Error("the study has no run " + std::to_string(index));
  const Run run{index / seeds.size(), seeds[index % seeds.size()]};  // runs()[index], without making them all
  const StudyCell& cell = cells[run.cell];
  if (cell.bodies)
    throw Error("the study's run " + std::to_string(index) + " is a body-evolution run (" + cell.name +
                "), which runs on threads, not MPI ranks");
  const StudyRobot& robot = robots[cell.robot];
  const EvolutionConfig c = configFor(cell, run.seed);
  return GaitProblem(robot.xml, robot.file.string(), c.settings, c.bounds, c.evaluationTime, c.protocol, c.evaluation);
}

std::string StudyDefinition::fingerprint() const {
  nlohmann::ordered_json j;
  j["name"] = name;
  for (const auto& robot : robots)
    j["robots"].push_back({{"file", robot.given}, {"content_fnv1a", fnv1a(robot.xml)}, {"bounds", robot.bounds}});
  j["gait_models"] = gaitModels;
  j["terrains"] = terrains;
  j["seeds"] = seeds;
  j["evolve"] = {{"algorithm", base.algorithm},
                 {"population", base.population},
                 {"generations", base.generations},
                 {"eval_time", base.evaluationTime},
                 {"bounds", base.bounds.toString()}};
  if (!base.evaluation.fitness.isDefault()) j["evolve"]["fitness"] = fitnessSpec(base.evaluation.fitness);
  if (!base.evaluation.objectives.empty()) j["evolve"]["objectives"] = objectivesSpec(base.evaluation.objectives);
  j["options"] = {{"protocol", protocolName(base.protocol)}, {"settings", settingsObject(base.settings)}};
  // Only a study with body cells has the key: the fingerprints of the others stay as they were.
  for (const auto& cell : bodyCells) {
    nlohmann::json config = cell.config.toJson();
    config.erase("seed");
    j["bodies"].push_back({{"name", cell.name}, {"config", config}});
  }
  // Every file the runs read, by its content (round 3's studies recorded the robots' only).
  for (const auto& input : inputs)
    j["inputs"].push_back({{"key", input.key}, {"file", input.given}, {"content_fnv1a", input.contentHash}});
  return j.dump(2);
}

}  // namespace hormodular::study
