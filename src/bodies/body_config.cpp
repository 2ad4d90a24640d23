// SPDX-License-Identifier: GPL-3.0-or-later
// A body-evolution run's options: their checks, run.json both ways, and the MAP-Elites descriptors.
#include <algorithm>
#include <map>

#include "app/run_request.hpp"
#include "bodies/body_evolution.hpp"
#include "hormodular/error.hpp"
#include "hormodular/evolve/algorithms.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/files.hpp"
#include "hormodular/gait/gait_model.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular::bodies {

namespace {

class ModuleCount final : public BodyDescriptor {
 public:
  std::string name() const override { return "modules"; }
  std::string help() const override { return "the number of modules, one cell per count in --modules"; }
  int value(const RobotDescription& body) const override { return body.moduleCount(); }
  std::pair<int, int> range(const BodyLimits& limits) const override { return {limits.minModules, limits.maxModules}; }
};

class LimbCount final : public BodyDescriptor {
 public:
  std::string name() const override { return "limbs"; }
  std::string help() const override { return "the number of leaf modules (limb ends), 2 to 8 and more"; }
  int value(const RobotDescription& body) const override { return limbCount(body); }
  // A tree of n >= 2 modules has 2 to n - 1 leaves (2 for n = 2); a lone module none.
  std::pair<int, int> range(const BodyLimits& limits) const override {
    if (limits.maxModules < 2) return {0, 0};
    return {limits.minModules >= 2 ? 2 : 0, std::clamp(limits.maxModules - 1, 2, 8)};
  }
};

class Depth final : public BodyDescriptor {
 public:
  std::string name() const override { return "depth"; }
  std::string help() const override { return "connections from module 0 to the farthest module, 1 to 10 and more"; }
  int value(const RobotDescription& body) const override { return bodyDepth(body); }
  std::pair<int, int> range(const BodyLimits& limits) const override {
    return {limits.maxModules > 1 ? 1 : 0, std::clamp(std::min(limits.maxDepth, limits.maxModules - 1), 1, 10)};
  }
};

}  // namespace

const NumberRule& bodyNumberRule(const std::string& flag) {
  static const std::map<std::string, NumberRule> rules{{"--bodies", NumberRule::wholeBetween(1, 1000000)},
                                                       {"--population", NumberRule::wholeBetween(1, 100000)},
                                                       {"--batch", NumberRule::wholeBetween(1, 100000)},
                                                       {"--crossover", NumberRule::between(0, 1)},
                                                       {"--max-depth", NumberRule::wholeBetween(1, kMaxBodyModules)},
                                                       {"--inner-budget", NumberRule::wholeBetween(1, 10000000)},
                                                       {"--inner-population", NumberRule::wholeBetween(1, 100000)}};
  return rules.at(flag);
}

const BodyDescriptorRegistry& bodyDescriptors() {
  static const BodyDescriptorRegistry registry(
      "body descriptor", {std::make_shared<ModuleCount>(), std::make_shared<LimbCount>(), std::make_shared<Depth>()});
  return registry;
}

std::optional<bool> parseInheritance(const std::string& word) {
  if (word == "none") return false;
  if (word == "lamarckian") return true;
  return std::nullopt;
}

void addStartBody(BodyEvolutionConfig& config, const std::string& file) {
  loadRobotFile(file);  // an error naming the file and line, before anything is written
  config.startFiles.push_back(file);
  config.startBodies.push_back(readTextFile(file));
}

unsigned BodyEvolutionConfig::innerGenerations() const {
  return innerPopulation == 0 ? 0 : innerBudget / innerPopulation - 1;
}

void BodyEvolutionConfig::validate(app::OptionStyle style) const {
  validate([style](const std::string& flag) { return app::spelled(flag, style); });
}

void BodyEvolutionConfig::validate(const std::function<std::string(const std::string& flag)>& named) const {
  if (algorithm != "generational" && algorithm != "map-elites")
    throw Error(named("--algorithm") + ": \"" + algorithm +
                "\" is not a body-evolution algorithm (known: generational or map-elites)");
  checkNumber(bodies, bodyNumberRule("--bodies"), {}, named("--bodies"));
  checkNumber(population, bodyNumberRule("--population"), {}, named("--population"));
  checkNumber(batch, bodyNumberRule("--batch"), {}, named("--batch"));
  checkNumber(crossover, bodyNumberRule("--crossover"), {}, named("--crossover"));
  limits.validate(named("--modules"));
  checkNumber(limits.maxDepth, bodyNumberRule("--max-depth"), {}, named("--max-depth"));
  checkNumber(seed, seedRule(), {}, named("--seed"));
  if (startBodies.size() > population)
    throw Error(named("--from") + ": " + std::to_string(startBodies.size()) + " start bodies, more than the " +
                std::to_string(population) + " of " + named("--population"));
  if (descriptors.size() != 2 || descriptors[0] == descriptors[1])
    throw Error(named("--descriptors") +
                ": give two different descriptors, NAME,NAME (known: " + namesInWords(bodyDescriptors().names()) + ")");
  for (const auto& d : descriptors) bodyDescriptors().get(d, named("--descriptors"));
  const auto inner = evolutionAlgorithms().get(innerAlgorithm, named("--inner-algorithm"));
  checkNumber(innerPopulation, bodyNumberRule("--inner-population"), {}, named("--inner-population"));
  if (innerPopulation < inner->minimumPopulation())
    throw Error(named("--inner-population") + ": " + innerAlgorithm + " needs a population of at least " +
                std::to_string(inner->minimumPopulation()) + ", not " + std::to_string(innerPopulation));
  checkNumber(innerBudget, bodyNumberRule("--inner-budget"), {}, named("--inner-budget"));
  if (innerBudget < 2 * innerPopulation)
    throw Error(named("--inner-budget") + ": " + std::to_string(innerBudget) +
                " evaluations do not make two generations of " + std::to_string(innerPopulation) + " (" +
                named("--inner-population") + "); give at least " + std::to_string(2 * innerPopulation));
  checkNumber(evaluationTime, evaluationTimeRule(), {}, named("--eval-time"));
  const auto model = gaitModels().get(gaitModel, named("--gait-model"));
  bounds.checkFits(*model);
  if (fitness.definition().lowerIsBetter())
    throw Error(named("--fitness") + ": " + fitnessSpec(fitness) +
                " is lower-is-better, and body evolution keeps the bodies that score highest (give it to evolve, "
                "or as one of evolve --objectives)");
}

nlohmann::json BodyEvolutionConfig::toJson() const {
  nlohmann::json j = {{"format", "hormodular body evolution 1"},
                      {"algorithm", algorithm},
                      {"bodies", bodies},
                      {"population", population},
                      {"batch", batch},
                      {"crossover", crossover},
                      {"modules", {limits.minModules, limits.maxModules}},
                      {"max_depth", limits.maxDepth},
                      {"seed", seed},
                      {"from", startFiles},
                      {"from_xml", startBodies},
                      {"descriptors", descriptors},
                      {"inner_algorithm", innerAlgorithm},
                      {"inner_budget", innerBudget},
                      {"inner_population", innerPopulation},
                      {"eval_time", evaluationTime},
                      {"gait_model", gaitModel},
                      {"inheritance", lamarckian ? "lamarckian" : "none"},
                      {"bounds", bounds.toString()},
                      {"module", settings.module.name}};
  if (!fitness.isDefault()) j["fitness"] = fitnessSpec(fitness);  // run.json of a speed run as before issue 38
  return j;
}

BodyEvolutionConfig BodyEvolutionConfig::fromJson(const nlohmann::json& j, const std::string& file) {
  try {
    if (j.at("format") != "hormodular body evolution 1")
      throw Error({file, 0}, "not a body-evolution run (format " + j.at("format").dump() + ")");
    BodyEvolutionConfig c;
    c.algorithm = j.at("algorithm").get<std::string>();
    c.bodies = j.at("bodies").get<unsigned>();
    c.population = j.at("population").get<unsigned>();
    c.batch = j.at("batch").get<unsigned>();
    c.crossover = j.at("crossover").get<double>();
    c.limits.minModules = j.at("modules").at(0).get<int>();
    c.limits.maxModules = j.at("modules").at(1).get<int>();
    c.limits.maxDepth = j.at("max_depth").get<int>();
    c.seed = j.at("seed").get<std::uint32_t>();
    c.startFiles = j.at("from").get<std::vector<std::string>>();
    c.startBodies = j.at("from_xml").get<std::vector<std::string>>();
    c.descriptors = j.at("descriptors").get<std::vector<std::string>>();
    c.innerAlgorithm = j.at("inner_algorithm").get<std::string>();
    c.innerBudget = j.at("inner_budget").get<unsigned>();
    c.innerPopulation = j.at("inner_population").get<unsigned>();
    c.evaluationTime = j.at("eval_time").get<double>();
    c.gaitModel = j.at("gait_model").get<std::string>();
    // Before issue 38 every body scored its speed.
    if (j.contains("fitness")) c.fitness = parseFitness(j.at("fitness").get<std::string>(), "\"fitness\"");
    c.lamarckian = j.at("inheritance").get<std::string>() == "lamarckian";
    c.bounds = GenotypeBounds::parse(j.at("bounds").get<std::string>());
    c.settings = withModule(SimulationSettings{}, j.at("module").get<std::string>());
    c.validate();
    return c;
  } catch (const nlohmann::json::exception& e) {
    throw Error({file, 0}, std::string("not a body-evolution run.json: ") + e.what());
  } catch (const Error& e) {
    throw Error({file, 0}, e.message());
  }
}

}  // namespace hormodular::bodies
