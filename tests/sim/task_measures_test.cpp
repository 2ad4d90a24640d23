// SPDX-License-Identifier: GPL-3.0-or-later
// The fitness measures against hand-computed cases, and the simulation's energy, mass and turn
// against what an independent sum over the same steps gives (docs/tasks.md).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "error_text.hpp"
#include "hormodular/robot/fitness.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/sim/mujoco_backend.hpp"

namespace hormodular {
namespace {

using hormodular::testing::errorOf;

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

// 10 s from (1, 2) to (4, 6): 5 m at 53.13°; 2 J; 0.5 kg; a quarter turn clockwise.
RunResult handRun() {
  RunResult r;
  r.simulatedTime = 10;
  r.distance = 5;
  r.speed = 0.5;
  r.measures = RunMeasures{10, {1, 2, 0}, {4, 6, 0}, RobotWork{2, 0.5, -std::numbers::pi / 2}};
  return r;
}

double scoreOf(const std::string& spec, const RunResult& run = handRun()) {
  return parseFitness(spec).score(run).value();
}

TEST(FitnessMeasures, EachScoresAHandComputedRun) {
  EXPECT_DOUBLE_EQ(scoreOf("speed"), 0.5);
  EXPECT_NEAR(scoreOf("direction:0"), 0.3, 1e-15);
  EXPECT_NEAR(scoreOf("direction:90"), 0.4, 1e-15);
  EXPECT_NEAR(scoreOf("direction:180"), -0.3, 1e-15);
  EXPECT_NEAR(scoreOf("direction:-90"), -0.4, 1e-15);
  EXPECT_NEAR(scoreOf("direction:53.130102354155978"), 0.5, 1e-12);
  // Towards (4, 6) from (1, 2): 5 m closer, all of it.
  EXPECT_NEAR(scoreOf("target:4:6"), 0.5, 1e-15);
  // (1, 6): 4 m away at the start, 3 at the end.
  EXPECT_NEAR(scoreOf("target:1:6"), 0.1, 1e-15);
  // (−2, −2): 5 m away at the start, √(36 + 64) = 10 at the end.
  EXPECT_NEAR(scoreOf("target:-2:-2"), -0.5, 1e-15);
  // −π/2 over 10 s.
  EXPECT_NEAR(scoreOf("turn"), -std::numbers::pi / 20, 1e-15);
  EXPECT_NEAR(scoreOf("turn:1"), -std::numbers::pi / 20, 1e-15);
  EXPECT_NEAR(scoreOf("turn:-1"), std::numbers::pi / 20, 1e-15);
  EXPECT_NEAR(scoreOf("turn:0"), std::numbers::pi / 20, 1e-15);
  // 2 J / (0.5 kg × 9.81 m/s² × 5 m).
  EXPECT_NEAR(scoreOf("cost-of-transport"), 2 / (0.5 * 9.81 * 5), 1e-15);
}

TEST(FitnessMeasures, UnitsAndDirectionsAreTheDocumentedOnes) {
  const auto& cot = parseFitness("cost-of-transport").definition();
  EXPECT_TRUE(cot.lowerIsBetter());
  EXPECT_EQ(cot.unit(), "");
  for (const char* name : {"speed", "direction:1", "target:1:1", "turn"})
    EXPECT_FALSE(parseFitness(name).definition().lowerIsBetter()) << name;
  EXPECT_DOUBLE_EQ(parseFitness("turn").definition().displayScale(), 180 / std::numbers::pi);
  EXPECT_EQ(parseFitness("direction:100").definition().unit(), "cm/s");
  EXPECT_EQ(fitnessSpec(parseFitness("target:1.5:-2")), "target:1.5:-2");
  EXPECT_EQ(fitnessSpec(parseFitness("turn:1")), "turn");
  EXPECT_EQ(fitnessSpec(parseFitness("turn:-1")), "turn:-1");
}

TEST(FitnessMeasures, ARunThatWentNowhereHasALargeFiniteCostAndNoWorkIsNotMeasured) {
  RunResult still = handRun();
  still.measures->end = still.measures->start;
  EXPECT_NEAR(scoreOf("cost-of-transport", still), 2 / (0.5 * 9.81 * kLeastTransportDistance), 1e-9);
  RunResult real = handRun();
  real.measures->work.reset();
  EXPECT_FALSE(parseFitness("cost-of-transport").score(real));
  EXPECT_FALSE(parseFitness("turn").score(real));
  EXPECT_NEAR(*parseFitness("direction:0").score(real), 0.3, 1e-15);
  const RunTaskMeasures m = taskMeasures(*handRun().measures);
  EXPECT_NEAR(m.headingDeg, 53.130102354155978, 1e-12);
  EXPECT_NEAR(*m.yawRateDegS, -9, 1e-12);
  EXPECT_DOUBLE_EQ(*m.energy, 2);
}

TEST(FitnessMeasures, BadSpecsAreRefusedNamingTheFlag) {
  const std::pair<const char*, const char*> cases[] = {
      {"direction", "is not of the form direction:DEG"},
      {"direction:nan", "the heading nan is not a finite number"},
      {"direction:inf", "the heading inf is not a finite number"},
      {"direction:1e300", "out of range"},
      {"direction:1:2", "is not of the form direction:DEG"},
      {"target:1", "is not of the form target:X:Y"},
      {"target:1:nan", "the y nan is not a finite number"},
      {"target:1e300:0", "out of range"},
      {"turn:2", "out of range"},
      {"turn:0.5", "whole number"},
      {"cost-of-transport:1", "is not of the form cost-of-transport"},
      {"walk", "\"walk\" is not a fitness measure (known: cost-of-transport, direction, speed, target or turn)"},
  };
  for (const auto& [spec, message] : cases) {
    const std::string error = errorOf([&] { parseFitness(spec, "--fitness"); });
    EXPECT_NE(error.find("--fitness"), std::string::npos) << spec << ": " << error;
    EXPECT_NE(error.find(message), std::string::npos) << spec << ": " << error;
  }
}

Genotype gaitOf(int modules, double amplitude) {
  Genotype g;
  for (int i = 0; i < modules; ++i) g.modules.push_back({amplitude, 0, 90.0 * i});
  g.frequency = 1.0;
  return g;
}

TEST(SimulatedWork, TheEnergyIsTheSumOfTorqueTimesJointSpeedOverEveryStep) {
  const RobotPtr robot = loadRobotFile(kSource / "robots" / "multidof-7-tripod.xml").robot;
  MujocoSimulation sim(MujocoModel::build(robot, {}));
  OpenLoopController controller(gaitOf(robot->moduleCount(), 40));
  const double dt = sim.stepPeriod();
  double energy = 0;
  std::vector<double> targets(static_cast<size_t>(sim.jointCount()));
  const int steps = static_cast<int>(std::round(3.0 / dt));
  for (int k = 0; k < steps; ++k) {
    controller.jointTargets({k, k * dt, dt}, {}, targets);
    sim.setJointTargets(targets);
    sim.advance(dt);
    const auto torques = sim.jointTorques();
    const auto speeds = sim.jointSpeeds();
    for (size_t i = 0; i < torques.size(); ++i) energy += std::abs(torques[i] * speeds[i]) * dt;
  }
  const RobotWork work = sim.work().value();
  EXPECT_GT(energy, 1.0);
  EXPECT_NEAR(work.energy, energy, 1e-9 * energy);
  // 7 modules: the mass MuJoCo's model gives them.
  double mass = 0;
  for (int b = 1; b < sim.model().model()->nbody; ++b) mass += sim.model().model()->body_mass[b];
  EXPECT_NEAR(work.mass, mass, 1e-12);
  EXPECT_GT(work.mass, 0.1);
}

TEST(SimulatedWork, AStillRobotSpendsAlmostNothingAndDoesNotTurn) {
  const RobotPtr robot = loadRobotFile(kSource / "robots" / "multidof-7-tripod.xml").robot;
  MujocoSimulation sim(MujocoModel::build(robot, {}));
  OpenLoopController controller(gaitOf(robot->moduleCount(), 0));
  RunOptions options;
  options.duration = 5;
  const RunResult result = runController(sim, controller, options);
  const RobotWork work = result.measures->work.value();
  EXPECT_LT(work.energy, 0.01);  // settling onto the floor
  EXPECT_LT(std::abs(work.yaw), 1e-3);
}

TEST(SimulatedWork, TheTurnFollowsTheRootThroughWholeTurns) {
  // The root module's heading, sampled every step and unwrapped, against the backend's.
  const RobotPtr robot = loadRobotFile(kSource / "robots" / "multidof-7-tripod.xml").robot;
  MujocoSimulation sim(MujocoModel::build(robot, {}));
  Genotype turning = gaitOf(robot->moduleCount(), 50);
  for (size_t i = 0; i < turning.modules.size(); ++i) turning.modules[i].offset = i % 2 ? 20 : -20;
  OpenLoopController controller(turning);
  const double dt = sim.stepPeriod();
  const int root = sim.model().rootBody();
  const auto heading = [&] {
    const double* r = sim.data()->xmat + 9 * root;
    return std::atan2(r[3], r[0]);
  };
  double turned = 0, last = heading();
  std::vector<double> targets(static_cast<size_t>(sim.jointCount()));
  for (int k = 0; k < static_cast<int>(std::round(10.0 / dt)); ++k) {
    controller.jointTargets({k, k * dt, dt}, {}, targets);
    sim.setJointTargets(targets);
    sim.advance(dt);
    turned += std::remainder(heading() - last, 2 * std::numbers::pi);
    last = heading();
  }
  EXPECT_NEAR(sim.work()->yaw, turned, 1e-9);
  EXPECT_GT(std::abs(turned), 0.05);
}

}  // namespace
}  // namespace hormodular
