// SPDX-License-Identifier: GPL-3.0-or-later
// Discovery with the tree protocol over the concurrent transport: for the thesis robots and random
// trees of 10, 20 and 30 modules, over many transport seeds: the first communication step in which
// every module holds its final key ("first", counted from the start) and the step after which no key
// changes again ("settled"; they differ when a neighbour drops out for a moment under heavy loss),
// as median, 95th percentile and worst, against hormone loss, latency and clock drift (random
// phases and 100 ppm clocks throughout but in the "ideal" row). Also the share of runs that ended
// with the keys the ideal run gives.
// Usage: bench_concurrent [seeds, default 50]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/topology/random_robot.hpp"

using namespace hormodular;

namespace {

struct Condition {
  std::string name;
  TransportSettings transport;
};

long percentile(std::vector<long> values, double p) {
  std::sort(values.begin(), values.end());
  const size_t index = static_cast<size_t>(p * static_cast<double>(values.size() - 1) + 0.5);
  return values[std::min(index, values.size() - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 50;
  std::vector<std::pair<std::string, RobotPtr>> robots;
  for (const char* file : {"multidof-7-tripod", "multidof-9-quad", "multidof-11-2"})
    robots.emplace_back(file, loadRobotFile(std::string(HORMODULAR_SOURCE_DIR) + "/robots/" + file + ".xml").robot);
  for (int n : {10, 20, 30}) robots.emplace_back("tree-" + std::to_string(n), randomTree(n, 1, cad::defaultModule()));

  std::vector<Condition> conditions;
  const auto with = [](double loss, double latency, double drift, bool phase) {
    TransportSettings t;
    t.loss = loss;
    t.latencyMs = latency;
    t.driftPpm = drift;
    t.randomPhase = phase;
    t.forceConcurrent = true;
    return t;
  };
  conditions.push_back({"ideal", with(0, 0, 0, false)});
  for (double loss : {0.0, 0.05, 0.1, 0.2, 0.3})
    conditions.push_back({"loss " + std::to_string(static_cast<int>(loss * 100)) + " %", with(loss, 0, 100, true)});
  for (double latency : {20.0, 50.0, 100.0})
    conditions.push_back({"latency " + std::to_string(static_cast<int>(latency)) + " ms", with(0, latency, 100, true)});
  for (double drift : {1000.0, 10000.0})
    conditions.push_back({"drift " + std::to_string(static_cast<int>(drift)) + " ppm", with(0, 0, drift, true)});
  conditions.push_back({"10 %, 20 ms, 1 %", with(0.1, 20, 10000, true)});

  std::printf("%-18s %-18s %6s | %-20s | %-20s | %7s %7s\n", "", "", "", "first: median p95 max",
              "settled: median p95 max", "", "");
  std::printf("%-18s %-18s %6s | %6s %6s %6s | %6s %6s %6s | %7s %7s\n", "condition", "robot", "ideal", "", "", "", "",
              "", "", "correct", "settled");
  for (const auto& [name, robot] : robots) {
    const ProtocolOutcome ideal = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr});
    for (const Condition& condition : conditions) {
      std::vector<long> steps, first;
      int correct = 0, settled = 0;
      const int runs = condition.name == "ideal" ? 1 : seeds;
      for (int seed = 1; seed <= runs; ++seed) {
        TransportSettings t = condition.transport;
        t.seed = static_cast<std::uint64_t>(seed);
        const ProtocolOutcome o = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr}, t);
        if (o.settled) {  // steps only where the run says it found the keys
          ++settled;
          steps.push_back(*o.discoveryCompleteStep);
          first.push_back(*o.firstCompleteStep);
        }
        bool same = o.configuration == ideal.configuration;
        for (size_t i = 0; i < ideal.modules.size(); ++i) same = same && o.modules[i].key == ideal.modules[i].key;
        correct += same;
      }
      if (steps.empty()) steps = first = {-1};
      std::printf("%-18s %-18s %6ld | %6ld %6ld %6ld | %6ld %6ld %6ld | %6.0f%% %6.0f%%\n", condition.name.c_str(),
                  name.c_str(), *ideal.discoveryCompleteStep, percentile(first, 0.5), percentile(first, 0.95),
                  *std::max_element(first.begin(), first.end()), percentile(steps, 0.5), percentile(steps, 0.95),
                  *std::max_element(steps.begin(), steps.end()), 100.0 * correct / runs, 100.0 * settled / runs);
    }
  }
  return 0;
}
