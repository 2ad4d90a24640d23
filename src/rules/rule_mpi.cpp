// SPDX-License-Identifier: GPL-3.0-or-later
#include "rules/rule_mpi.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <thread>

#include "evolve/mpi.hpp"
#include "hormodular/error.hpp"

namespace hormodular {

#ifdef HORMODULAR_HAVE_MPI

namespace {

// The bodies of the run whose options (run.json's text) a task names, built once.
class BodyCache {
 public:
  const std::vector<RuleBody>& bodies(const std::string& runText, RuleBodySet set) {
    if (runText != runText_) {
      const auto config = ruleRunConfig(nlohmann::json::parse(runText), "(rank 0's run.json)");
      auto [training, test] = loadRuleBodies(config);
      seconds_ = config.evaluationTime;
      training_ = std::move(training);
      test_ = std::move(test);
      runText_ = runText;
    }
    return set == RuleBodySet::Training ? training_ : test_;
  }
  double seconds() const { return seconds_; }  // of the run last named

 private:
  std::string runText_;
  double seconds_ = 0;
  std::vector<RuleBody> training_, test_;
};

const char* setName(RuleBodySet set) {
  return set == RuleBodySet::Training ? "training" : "test";
}

RuleBodySet setOf(const std::string& name) {
  if (name == "training") return RuleBodySet::Training;
  if (name == "test") return RuleBodySet::Test;
  throw Error("a task for body set \"" + name + "\", neither training nor test");
}

// One (rule, body) pair: its speed (m/s) as ruleSpeed() gives it.
double walkTask(const nlohmann::json& task, BodyCache& cache, std::string& ruleText, std::optional<ModuleRule>& rule) {
  const auto& bodies = cache.bodies(task.at("run").get<std::string>(), setOf(task.at("set").get<std::string>()));
  const auto body = task.at("body").get<size_t>();
  if (body >= bodies.size())
    throw Error("a task for body " + std::to_string(body) + " of a set of " + std::to_string(bodies.size()));
  if (const auto& text = task.at("rule").get_ref<const std::string&>(); !rule || text != ruleText) {
    rule = ModuleRule::parse(text, "(rank 0's rule)");
    ruleText = text;
  }
  return ruleSpeed(bodies[body], *rule, cache.seconds());
}

}  // namespace

RuleWalker mpiRuleWalker(const RuleEvolutionConfig& config, unsigned workers) {
  const std::string runText = ruleRunJson(config).dump();
  // Rank 0's own copy of the bodies: their sizes order the tasks; with no worker rank it walks them.
  auto local = std::make_shared<BodyCache>();
  return [runText, local, workers](const std::vector<ModuleRule>& rules, RuleBodySet set) {
    const auto& bodies = local->bodies(runText, set);
    std::vector<std::vector<double>> speeds(rules.size(), std::vector<double>(bodies.size()));
    if (mpiRankCount() < 2) {
      for (size_t r = 0; r < rules.size(); ++r) speeds[r] = ruleSpeeds(bodies, rules[r], local->seconds(), workers);
      return speeds;
    }
    std::vector<std::string> ruleTexts;
    for (const auto& rule : rules) ruleTexts.push_back(rule.text());
    // Task t walks rule t / bodies.size() on body order[t % bodies.size()]: the largest bodies first,
    // so that the last tasks out are short ones.
    std::vector<size_t> order(bodies.size());
    std::iota(order.begin(), order.end(), size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return bodies[a].robot->moduleCount() > bodies[b].robot->moduleCount();
    });
    std::vector<nlohmann::json> tasks;
    for (size_t t = 0; t < rules.size() * bodies.size(); ++t)
      tasks.push_back({{"run", runText},
                       {"set", setName(set)},
                       {"body", order[t % bodies.size()]},
                       {"rule", ruleTexts[t / bodies.size()]}});
    mpiJsonTasks(tasks, [&](size_t index, const nlohmann::json& speed) {
      // JSON's numbers read back to the same bits; NaN is null
      speeds.at(index / bodies.size()).at(order.at(index % bodies.size())) =
          speed.is_null() ? std::numeric_limits<double>::quiet_NaN() : speed.get<double>();
    });
    return speeds;
  };
}

void runRuleMpiWorker() {
  BodyCache cache;
  std::string ruleText;
  std::optional<ModuleRule> rule;
  runMpiJsonWorker([&](const nlohmann::json& task) -> nlohmann::json { return walkTask(task, cache, ruleText, rule); });
}

#else

RuleWalker mpiRuleWalker(const RuleEvolutionConfig&, unsigned) {
  throw Error("this build has no MPI (install libopenmpi-dev)");
}
void runRuleMpiWorker() {
  throw Error("this build has no MPI (install libopenmpi-dev)");
}

#endif

}  // namespace hormodular
