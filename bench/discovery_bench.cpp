// SPDX-License-Identifier: GPL-3.0-or-later
// Discovery with the tree protocol on random trees and snakes of 10 to 1000 modules: communication
// steps (against the bound 2·radius + 1), CPU time per communication step of the whole robot, and
// the largest hormone payload. Usage: bench_discovery [seeds per size, default 5]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <queue>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/topology/random_robot.hpp"

using namespace hormodular;

namespace {

double cpuSeconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

void measure(const char* kind, int modules, int seeds) {
  long worstSteps = 0, worstBound = 0, steps = 0;
  std::size_t payload = 0;
  double cpu = 0;
  long communicationSteps = 0;
  bool withinBound = true;
  for (int seed = 1; seed <= seeds; ++seed) {
    const RobotPtr robot =
        kind[0] == 't' ? randomTree(modules, static_cast<std::uint64_t>(seed), cad::defaultModule()) : snake(modules);
    const double start = cpuSeconds();
    const ProtocolOutcome outcome = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr});
    cpu += cpuSeconds() - start;
    const long bound = 2L * treeRadius(*robot) + 1;
    const long taken = outcome.discoverySteps.value_or(-1);
    withinBound = withinBound && taken >= 0 && taken <= bound;
    steps += taken;
    worstSteps = std::max(worstSteps, taken);
    worstBound = std::max(worstBound, bound);
    payload = std::max(payload, outcome.maxPayloadBytes);
    communicationSteps += *outcome.discoveryCompleteStep + 3;  // the dry run stops two steps after the last key
    if (kind[0] == 's') break;                                 // a snake has one shape
  }
  const int runs = kind[0] == 's' ? 1 : seeds;
  std::printf("%-6s %7d %10.1f %10ld %10ld %10s %14.1f %10zu\n", kind, modules, static_cast<double>(steps) / runs,
              worstSteps, worstBound, withinBound ? "yes" : "NO", 1e6 * cpu / static_cast<double>(communicationSteps),
              payload);
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  std::printf("%-6s %7s %10s %10s %10s %10s %14s %10s\n", "shape", "modules", "steps", "worst", "2r+1 max", "bound",
              "us/comm step", "payload B");
  for (const char* kind : {"tree", "snake"})
    for (int n : {10, 30, 100, 300, 1000}) measure(kind, n, seeds);
  return 0;
}
