// SPDX-License-Identifier: GPL-3.0-or-later
// The cpg gait model over the hormone links: phase locking from random phases, under drifting
// clocks and lossy links, the payload limit; the default gait of a configuration with no table.
#include "hormodular/gait/cpg.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/topology/random_robot.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

RobotPtr robot(const std::string& file) {
  return loadRobotFile(kSource / "robots" / file).robot;
}

std::shared_ptr<const GaitLibrary> treeGaits() {
  return std::make_shared<GaitLibrary>(readGaitLibrary(kSource / "gaits/tree", {}, nullptr));
}

ModuleProgramSetup setupFor(const std::string& model, std::shared_ptr<const GaitLibrary> gaits = treeGaits()) {
  ModuleProgramSetup setup{Protocol::tree(), std::move(gaits)};
  setup.gaitModel = gaitModels().get(model);
  return setup;
}

// Control step k (5 ms) of a run without physics; in lock step, a communication every 20 steps.
double controlStep(HormoneController& controller, long k, std::vector<double>& targets) {
  const ControlTick tick{k, static_cast<double>(k) * 0.005, 0.005};
  const bool communication = !controller.concurrent() && k % 20 == 0;
  if (communication) controller.communicate(k / 20, tick, {});
  controller.jointTargets(tick, {}, targets);
  if (communication) controller.deliver(k / 20);
  return tick.time;
}

// Runs the controller without physics for `seconds` and returns the largest neighbour phase error
// at each whole second.
std::vector<double> phaseErrors(HormoneController& controller, double seconds) {
  std::vector<double> targets(controller.moduleCount());
  std::vector<double> errors;
  const long steps = std::lround(seconds / 0.005);
  for (long k = 0; k <= steps; ++k) {
    const double time = controlStep(controller, k, targets);
    if (k % 200 == 0) errors.push_back(controller.phaseErrorDeg(time).value_or(999));
  }
  return errors;
}

TransportSettings clocksAsOnRealBoards(double driftPpm, double loss, std::uint64_t seed) {
  TransportSettings t;
  t.driftPpm = driftPpm;
  t.randomPhase = true;
  t.loss = loss;
  t.seed = seed;
  return t;
}

// From power-on at random phases (discovery takes the first 0.5–0.9 s) every neighbour pair is
// within 10 degrees by 3 s on the tripod, the quad and Walker-6; MultiDof-11-2's legs are chains
// of four, the slowest to pull together: by 6 s (bench/cpg-locking.sh measures it on more seeds).
TEST(Cpg, NeighboursLockFromRandomPhasesWithinSecondsOnDriftingLossyClocks) {
  for (const char* file : {"multidof-7-tripod.xml", "multidof-9-quad.xml", "multidof-11-2.xml", "walker-6.xml"})
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const size_t lockedBy = std::string(file) == "multidof-11-2.xml" ? 6 : 3;
      HormoneController controller(robot(file), setupFor("cpg"), clocksAsOnRealBoards(10000, 0.1, seed));
      const auto errors = phaseErrors(controller, 60);
      EXPECT_GT(*std::max_element(errors.begin(), errors.begin() + 2), 10.0)
          << file << " seed " << seed << ": the power-on phases should start apart";
      for (size_t s = lockedBy; s < errors.size(); ++s)
        ASSERT_LE(errors[s], 10.0) << file << " seed " << seed << " at " << s << " s";
    }
}

TEST(Cpg, TheSinusoidOnTheSameClocksDriftsApart) {
  HormoneController controller(robot("multidof-7-tripod.xml"), setupFor("sinusoid"),
                               clocksAsOnRealBoards(10000, 0.1, 1));
  // The sinusoid shares no phase: the controller has nothing to compare.
  EXPECT_EQ(phaseErrors(controller, 2).back(), 999);
}

TEST(Cpg, LockedPhaseDifferencesAreTheTablesUnderLatency) {
  // The transport's latency and the wait until the next communication are allowed for: locked,
  // every neighbour pair's phase difference averages the table's within 5 degrees (uncompensated,
  // 50 ms would cost ~9 degrees a hop at this frequency). Each hormone's latency varies by ±50 %,
  // so the momentary error is larger.
  for (double latency : {0.0, 50.0}) {
    TransportSettings t = clocksAsOnRealBoards(1000, 0, 4);
    t.latencyMs = latency;
    HormoneController controller(robot("multidof-11-2.xml"), setupFor("cpg"), t);
    std::vector<double> targets(controller.moduleCount());
    std::map<std::pair<int, int>, double> sum;
    int samples = 0;
    double worst = 0;
    for (long k = 0; k <= 6000; ++k) {
      const double time = controlStep(controller, k, targets);
      if (k >= 2000 && k % 20 == 0) {
        ++samples;
        for (const auto& p : controller.phasePairs(time)) {
          sum[{p.a, p.b}] += p.errorDeg;
          worst = std::max(worst, std::abs(p.errorDeg));
        }
      }
    }
    ASSERT_EQ(sum.size(), 10u);  // MultiDof-11-2's ten bolted pairs
    for (const auto& [pair, total] : sum)
      EXPECT_LE(std::abs(total / samples), 5.0) << latency << " ms, modules " << pair.first << "-" << pair.second;
    EXPECT_LE(worst, latency > 0 ? 20.0 : 5.0) << latency << " ms";
  }
}

TEST(Cpg, InLockStepACpgRunsTheSinusoidsGait) {
  const auto r = robot("multidof-7-tripod.xml");
  HormoneController cpg(r, setupFor("cpg")), sinusoid(r, setupFor("sinusoid"));
  std::vector<double> a(7), b(7);
  double worst = 0;
  for (long k = 0; k < 4000; ++k) {
    controlStep(cpg, k, a);
    controlStep(sinusoid, k, b);
    for (size_t i = 0; i < 7; ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  }
  EXPECT_LT(worst, 0.1);  // degrees of joint angle: the phase on the wire has 2^16 steps a turn
  EXPECT_LT(*cpg.phaseErrorDeg(20.0), 0.1);
  EXPECT_EQ(cpg.maxPayloadBytes(), kMaxPayloadBytes);  // TreeHead 16, Phase 2
}

TEST(Cpg, ModuleThreadsRunTheSameCoupledGaitAsOneThread) {
  const auto r = robot("multidof-9-quad.xml");
  TransportSettings threads;
  threads.threads = true;
  HormoneController one(r, setupFor("cpg")), many(r, setupFor("cpg"), threads);
  std::vector<double> a(9), b(9);
  for (long k = 0; k < 400; ++k) {
    controlStep(one, k, a);
    controlStep(many, k, b);
    ASSERT_EQ(a, b) << "control step " << k;
  }
  EXPECT_TRUE(many.phaseErrorDeg(2.0).has_value());
}

TEST(Cpg, WithoutCouplingTheRandomPhasesStayApart) {
  // The same run with K = 0 in every row: nothing pulls the phases together.
  auto gaits = std::make_shared<GaitLibrary>(*treeGaits());
  for (auto& [configuration, table] : gaits->tables) {
    GaitTable uncoupled;
    for (const auto& [key, p] : table.rows()) uncoupled.set(key, {p.amplitude, p.offset, p.phase, {0.0}});
    table = uncoupled;
  }
  gaits->gaitModel = "cpg";
  HormoneController controller(robot("multidof-7-tripod.xml"), setupFor("cpg", gaits),
                               clocksAsOnRealBoards(10000, 0.1, 1));
  const auto errors = phaseErrors(controller, 10);
  EXPECT_GT(errors.back(), 10.0);
}

TEST(Cpg, ThePhaseOnTheWireRoundTrips) {
  for (double phase : {0.0, 1.0, 3.14159, 6.28, -1.0, 100.0}) {
    const double back = phaseFromWire(phaseToWire(phase));
    EXPECT_NEAR(std::remainder(back - phase, 2 * std::numbers::pi), 0.0, 2 * std::numbers::pi / 65536);
  }
}

TEST(DefaultGait, AConfigurationWithNoTableRunsTheDefaultGaitEveryModuleDerives) {
  const auto r = robot("multidof-7-tripod.xml");
  auto others = std::make_shared<GaitLibrary>(*treeGaits());
  const auto outcome = runProtocolDry(r, ModuleProgramSetup{Protocol::tree(), nullptr});
  others->tables.erase(*outcome.configuration);
  for (bool on : {true, false}) {
    auto setup = setupFor("sinusoid", others);
    setup.defaultGait = on;
    const auto run = runProtocolDry(r, setup);
    for (const auto& m : run.modules) {
      EXPECT_EQ(m.gait, on ? GaitOrigin::Default : GaitOrigin::None);
      EXPECT_EQ(m.parameters.has_value(), on);
    }
    if (!on) continue;
    // The root's phase is 0; the three legs hang from different connectors of the root, so no
    // two of them swing in phase.
    std::set<double> phases;
    for (const auto& m : run.modules) phases.insert(m.parameters->phase);
    EXPECT_GE(phases.size(), 4u);
    for (const auto& m : run.modules)
      if (m.isHead) {
        EXPECT_EQ(m.parameters->phase, 0.0);
      }
  }
  // With its table, the table's gait.
  for (const auto& m : runProtocolDry(r, setupFor("sinusoid")).modules) EXPECT_EQ(m.gait, GaitOrigin::Table);
}

TEST(DefaultGait, EveryRandomTreeGetsAGaitInEveryModule) {
  for (int n : {1, 5, 17, 30}) {
    const auto r = randomTree(n, static_cast<std::uint64_t>(n), cad::defaultModule());
    const auto run = runProtocolDry(r, setupFor("cpg"));
    for (const auto& m : run.modules) EXPECT_EQ(m.gait, GaitOrigin::Default) << n << " modules";
  }
}

}  // namespace
}  // namespace hormodular
