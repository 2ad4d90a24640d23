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

#include "hormodular/error.hpp"

#ifdef HORMODULAR_HAVE_MPI
#include <mpi.h>
#endif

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

// The tags of evolve/mpi.cpp: its mpiStop() ends this worker loop too.
constexpr int kWorkTag = 1, kResultTag = 2, kStopTag = 3;

void sendText(const std::string& text, int to, int tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

std::string receiveText(int from, int tag, MPI_Status& status) {
  MPI_Probe(from, tag, MPI_COMM_WORLD, &status);
  int count = 0;
  MPI_Get_count(&status, MPI_CHAR, &count);
  std::string text(static_cast<size_t>(std::max(count, 0)), '\0');
  MPI_Recv(text.data(), count, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return text;
}

}  // namespace

RuleWalker mpiRuleWalker(const RuleEvolutionConfig& config, unsigned workers) {
  const std::string runText = ruleRunJson(config).dump();
  // Rank 0's own copy of the bodies: their sizes order the tasks; with no worker rank it walks them.
  auto local = std::make_shared<BodyCache>();
  return [runText, local, workers](const std::vector<ModuleRule>& rules, RuleBodySet set) {
    const auto& bodies = local->bodies(runText, set);
    std::vector<std::vector<double>> speeds(rules.size(), std::vector<double>(bodies.size()));
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (size < 2) {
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
    const size_t tasks = rules.size() * bodies.size();
    size_t sent = 0, received = 0;
    const auto sendTo = [&](int worker) {
      const size_t r = sent / bodies.size(), b = order[sent % bodies.size()];
      const nlohmann::json task = {
          {"index", sent}, {"run", runText}, {"set", setName(set)}, {"body", b}, {"rule", ruleTexts[r]}};
      sendText(task.dump(), worker, kWorkTag);
      ++sent;
    };
    for (int w = 1; w < size && sent < tasks; ++w) sendTo(w);
    while (received < tasks) {
      int ready = 0;
      MPI_Status status;
      while (!ready) {  // polled, so that rank 0 does not eat a core
        MPI_Iprobe(MPI_ANY_SOURCE, kResultTag, MPI_COMM_WORLD, &ready, &status);
        if (!ready) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      const auto message = nlohmann::json::parse(receiveText(status.MPI_SOURCE, kResultTag, status));
      ++received;
      if (sent < tasks) sendTo(status.MPI_SOURCE);
      if (message.contains("error"))
        throw Error("MPI rank " + std::to_string(status.MPI_SOURCE) + ": " + message["error"].get<std::string>());
      const auto index = message.at("index").get<size_t>();
      const auto& speed = message.at("speed");  // JSON's numbers read back to the same bits; NaN is null
      speeds.at(index / bodies.size()).at(order.at(index % bodies.size())) =
          speed.is_null() ? std::numeric_limits<double>::quiet_NaN() : speed.get<double>();
    }
    return speeds;
  };
}

void runRuleMpiWorker() {
  BodyCache cache;
  std::string ruleText;
  std::optional<ModuleRule> rule;
  for (;;) {
    MPI_Status status;
    const std::string text = receiveText(0, MPI_ANY_TAG, status);
    if (status.MPI_TAG == kStopTag) break;
    nlohmann::json reply;
    try {
      const auto task = nlohmann::json::parse(text);
      reply = {{"index", task.at("index")}, {"speed", walkTask(task, cache, ruleText, rule)}};
    } catch (const std::exception& e) {
      reply = {{"index", nullptr}, {"error", e.what()}};
    }
    sendText(reply.dump(), 0, kResultTag);
  }
  MPI_Finalize();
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
