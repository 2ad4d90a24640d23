// SPDX-License-Identifier: GPL-3.0-or-later
// A rule-evolution run's options: their checks, and run.json's form of them.
#include <array>
#include <cmath>

#include "hormodular/error.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/registry.hpp"
#include "hormodular/topology/body_variation.hpp"
#include "rules/rule_evolution.hpp"

namespace hormodular {

namespace fs = std::filesystem;

namespace {

constexpr const char* kRunFormat = "hormodular-rule-evolution-1";

NumberRule hiddenRule() {
  return NumberRule::wholeBetween(0, kMaxRuleHidden);
}
NumberRule sigmaRule() {
  return {0, 1, true, false, ""};
}

// Runs work(i) for i in [0, count) on up to `workers` threads; rethrows the first failure.
nlohmann::json configJson(const RuleEvolutionConfig& c) {
  const auto paths = [](const std::vector<fs::path>& files) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& f : files) list.push_back(f.string());
    return list;
  };
  nlohmann::json j = {{"format", kRunFormat},
                      {"bodies", paths(c.bodyFiles)},
                      {"random_bodies", c.randomBodies ? c.randomBodies->spec() : ""},
                      {"test_bodies", paths(c.testBodyFiles)},
                      {"random_test_bodies", c.randomTestBodies ? c.randomTestBodies->spec() : ""},
                      {"hidden", c.hidden},
                      {"population", c.population},
                      {"generations", c.generations},
                      {"seed", c.seed},
                      {"eval_time_s", c.evaluationTime},
                      {"sigma", c.sigma},
                      {"aggregate", ruleAggregateName(c.aggregate)},
                      {"from", c.from ? c.from->string() : ""},
                      {"algorithm", "cmaes"}};
  return j;
}

RuleEvolutionConfig configOf(const nlohmann::json& j, const std::string& file) {
  if (j.value("format", "") != kRunFormat)
    throw Error({file, 0}, "not a rule-evolution run (format " + std::string(kRunFormat) + ")");
  RuleEvolutionConfig c;
  for (const auto& f : j.at("bodies")) c.bodyFiles.push_back(f.get<std::string>());
  if (const auto s = j.at("random_bodies").get<std::string>(); !s.empty()) c.randomBodies = parseRandomBodies(s, file);
  for (const auto& f : j.at("test_bodies")) c.testBodyFiles.push_back(f.get<std::string>());
  if (const auto s = j.at("random_test_bodies").get<std::string>(); !s.empty())
    c.randomTestBodies = parseRandomBodies(s, file);
  c.hidden = j.at("hidden").get<int>();
  c.population = j.at("population").get<unsigned>();
  c.generations = j.at("generations").get<unsigned>();
  c.seed = j.at("seed").get<unsigned>();
  c.evaluationTime = j.at("eval_time_s").get<double>();
  c.sigma = j.at("sigma").get<double>();
  c.aggregate = parseRuleAggregate(j.at("aggregate").get<std::string>(), file);
  if (const auto s = j.at("from").get<std::string>(); !s.empty()) c.from = s;
  return c;
}

}  // namespace

int RandomBodies::modules(int i) const {
  if (count <= 1) return minModules;
  return minModules + static_cast<int>(std::lround(static_cast<double>(i) * (maxModules - minModules) / (count - 1)));
}

std::string RandomBodies::spec() const {
  return std::to_string(count) + ":" + std::to_string(minModules) + ":" + std::to_string(maxModules) + ":" +
         std::to_string(seed);
}

RandomBodies parseRandomBodies(const std::string& text, const std::string& option) {
  const auto fields = splitSpec(text);
  const std::string form = option + ": \"" + text + "\" is not N:MIN:MAX:SEED (N random trees of MIN to MAX modules)";
  if (fields.size() != 4) throw Error(form);
  std::array<double, 4> v{};
  const std::array<std::pair<const char*, NumberRule>, 4> rules{{{"N", NumberRule::wholeBetween(1, 1000)},
                                                                 {"MIN", NumberRule::wholeBetween(1, kMaxBodyModules)},
                                                                 {"MAX", NumberRule::wholeBetween(1, kMaxBodyModules)},
                                                                 {"SEED", NumberRule::wholeBetween(0, 4294967.0)}}};
  for (size_t i = 0; i < 4; ++i) {
    const auto value = parseNumber(fields[i]);
    if (!value) throw Error(form);
    checkNumber(*value, rules[i].second, {}, option + " " + rules[i].first);
    v[i] = *value;
  }
  RandomBodies bodies{static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]),
                      static_cast<unsigned>(v[3])};
  if (bodies.minModules > bodies.maxModules) throw Error(option + ": MIN " + fields[1] + " is above MAX " + fields[2]);
  return bodies;
}

RuleAggregate parseRuleAggregate(const std::string& text, const std::string& option) {
  if (text == "mean") return RuleAggregate::Mean;
  if (text == "min") return RuleAggregate::Min;
  if (text == "median") return RuleAggregate::Median;
  throw Error(option + ": \"" + text + "\" is not an aggregate (mean, min or median)");
}

std::string ruleAggregateName(RuleAggregate aggregate) {
  return aggregate == RuleAggregate::Mean ? "mean" : aggregate == RuleAggregate::Min ? "min" : "median";
}

void RuleEvolutionConfig::validate(OptionStyle style) const {
  const auto named = [style](const std::string& flag) { return spelled(flag, style); };
  if (bodyFiles.empty() && !randomBodies)
    throw Error("no training bodies: give " + named("--bodies") + " FILE… or " + named("--random-bodies") +
                " N:MIN:MAX:SEED");
  checkNumber(hidden, hiddenRule(), {}, named("--hidden"));
  checkNumber(population, NumberRule::wholeBetween(5, 10000), {}, named("--population"));
  checkNumber(generations, generationsRule(), {}, named("--generations"));
  checkNumber(seed, seedRule(), {}, named("--seed"));
  checkNumber(evaluationTime, evaluationTimeRule(), {}, named("--eval-time"));
  checkNumber(sigma, sigmaRule(), {}, named("--sigma"));
}

nlohmann::json ruleRunJson(const RuleEvolutionConfig& config) {
  return configJson(config);
}
RuleEvolutionConfig ruleRunConfig(const nlohmann::json& run, const std::string& file) {
  return configOf(run, file);
}

}  // namespace hormodular
