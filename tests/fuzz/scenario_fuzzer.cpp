// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: scenario files (simulate --scenario), checked against the tripod
// (robots/multidof-7-tripod.xml, read from the working directory: run from the source tree, as
// bench/fuzz-parsers.sh does). Any input gives events in time order with finite times or raises a
// hormodular::Error naming the file.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "hormodular/error.hpp"
#include "hormodular/robot/scenario.hpp"

using namespace hormodular;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const RobotPtr robot = [] {
    try {
      return loadRobotFile("robots/multidof-7-tripod.xml").robot;
    } catch (const Error& e) {
      std::fprintf(stderr, "scenario_fuzzer: %s (run from the source tree)\n", e.what());
      std::exit(2);
    }
  }();
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const Scenario scenario = parseScenario(text, "fuzz.scenario", *robot);
    double before = -1;
    for (const auto& e : scenario.events) {
      if (!std::isfinite(e.time) || e.time < before || e.text.empty()) std::abort();
      before = e.time;
    }
  } catch (const Error& e) {
    if (e.where().file != "fuzz.scenario") std::abort();
  }
  return 0;
}
