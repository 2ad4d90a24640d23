// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <optional>

#include "error_text.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/sim/mjcf.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "sim/mujoco_internal.hpp"

namespace hormodular {
namespace {

using hormodular::testing::errorOf;

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;
const char* kRobots[] = {"kusanagi-2.xml", "multidof-7-tripod.xml", "multidof-9-quad.xml", "multidof-11-2.xml"};

RobotPtr robot(const std::string& file) {
  return loadRobotFile(kSource / "robots" / file).robot;
}

Genotype still(int modules) {
  Genotype g;
  g.modules.assign(static_cast<size_t>(modules), OscillatorParams{0, 0, 0});
  g.frequency = 1.0;
  return g;
}

#define EXPECT_CONTAINS(text, part)                                \
  do {                                                             \
    const std::string message_ = (text);                           \
    EXPECT_NE(message_.find(part), std::string::npos) << message_; \
  } while (0)

RunResult runOpenLoop(const RobotPtr& r, const Genotype& g, double seconds, const SimulationSettings& s = {}) {
  MujocoSimulation sim(MujocoModel::build(r, s));
  OpenLoopController controller(g);
  RunOptions options;
  options.duration = seconds;
  return runController(sim, controller, options);
}

TEST(Simulation, ThesisTwoModuleTestMovesMoreThanTenCentimetres) {
  // Kusanagi-2, A = 60°, O = 0°, phases 0° and 120°, T = 1 s, 10 s (the thesis' first test).
  Genotype g;
  g.modules = {{60, 0, 0}, {60, 0, 120}};
  g.frequency = 1.0;
  const RunResult r = runOpenLoop(robot("kusanagi-2.xml"), g, 10.0);
  EXPECT_GT(*r.distance, 0.10);
  EXPECT_NEAR(*r.speed, *r.distance / 10.0, 1e-15);
}

// A library user who takes both defaults (issue 27): the control period is the timestep, and gives
// what the CLI's default run gives.
TEST(Simulation, TheDefaultRunOptionsFitTheDefaultSettings) {
  // The defaults as documented (docs/simulation.md): a 5 ms timestep, and one control step per
  // timestep when the options name no control period.
  EXPECT_EQ(SimulationSettings{}.timestep, 0.005);
  EXPECT_FALSE(RunOptions{}.controlPeriod);
  EXPECT_EQ(RunOptions{}.controlPeriodFor(0.005), 0.005);
  const auto tripod = robot("multidof-7-tripod.xml");
  Genotype g;
  g.modules.assign(7, OscillatorParams{30, 0, 0});
  g.frequency = 1.0;
  auto runWith = [&](std::optional<double> controlPeriod) {
    MujocoSimulation sim(MujocoModel::build(tripod, {}));
    OpenLoopController controller(g);
    RunOptions options;
    options.duration = 1.0;
    options.controlPeriod = controlPeriod;
    return runController(sim, controller, options);
  };
  const RunResult defaults = runWith(std::nullopt);
  const RunResult explicitFive = runWith(0.005);
  const RunResult explicitTen = runWith(0.010);
  EXPECT_EQ(defaults.controlSteps, 200);
  EXPECT_EQ(explicitTen.controlSteps, 100);
  // Default options are the 5 ms control period said out loud, bit for bit, and not another one.
  EXPECT_EQ(*defaults.distance, *explicitFive.distance);
  EXPECT_NE(*defaults.distance, *explicitTen.distance);
}

// The control period defaults to the timestep of the simulation it runs on, whatever that is: a run
// with another timestep and default options works, one control step per timestep.
TEST(Simulation, TheControlPeriodDefaultsToTheSimulationsTimestep) {
  const auto tripod = robot("multidof-7-tripod.xml");
  Genotype g;
  g.modules.assign(7, OscillatorParams{30, 0, 0});
  g.frequency = 1.0;
  SimulationSettings settings;
  settings.timestep = 0.002;
  MujocoSimulation sim(MujocoModel::build(tripod, settings));
  EXPECT_EQ(sim.stepPeriod(), 0.002);
  OpenLoopController controller(g);
  RunOptions options;
  options.duration = 1.0;
  const RunResult r = runController(sim, controller, options);
  EXPECT_EQ(r.controlSteps, 500);
  EXPECT_EQ(r.communicationSteps, 10);
  EXPECT_NEAR(r.simulatedTime, 1.0, 1e-12);
  // Asked for, it is what was asked: 0.004 s is two timesteps.
  MujocoSimulation other(MujocoModel::build(tripod, settings));
  OpenLoopController again(g);
  options.controlPeriod = 0.004;
  EXPECT_EQ(runController(other, again, options).controlSteps, 250);
  // One that is no whole number of timesteps is refused, naming both.
  MujocoSimulation third(MujocoModel::build(tripod, settings));
  OpenLoopController once(g);
  options.controlPeriod = 0.003;
  options.duration = 0.6;
  options.communicationPeriod = 0.3;
  try {
    runController(third, once, options);
    ADD_FAILURE() << "a 3 ms control period ran on 2 ms timesteps";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a whole number of 0.002 s timesteps"), std::string::npos) << e.what();
  }
}

TEST(Simulation, ServosHoldingZeroStayPut) {
  for (const char* file : kRobots) {
    const auto r = robot(file);
    const RunResult result = runOpenLoop(r, still(r->moduleCount()), 5.0);
    EXPECT_LT(*result.distance, 0.002) << file;
  }
}

TEST(Simulation, IsDeterministic) {
  const auto r = robot("multidof-9-quad.xml");
  Diagnostics notes;
  const Genotype g = readGenotype(kSource / "gaits/thesis/multidof-9-quad.genotype", r->moduleCount(), &notes);
  const RunResult a = runOpenLoop(r, g, 3.0);
  const RunResult b = runOpenLoop(r, g, 3.0);
  EXPECT_EQ(*a.distance, *b.distance);  // bit for bit
  EXPECT_GT(*a.distance, 0.0);
}

TEST(Simulation, StartsAtRestOnTheFloorWithoutOverlaps) {
  for (const char* file : kRobots) {
    const auto model = MujocoModel::build(robot(file), {});
    MujocoSimulation sim(model);
    const mjModel* m = model->model();
    const mjData* d = sim.data();
    const int floor = mj_name2id(m, mjOBJ_GEOM, "floor");
    ASSERT_GT(d->ncon, 0) << file;
    for (int i = 0; i < d->ncon; ++i) {
      const auto& c = d->contact[i];
      EXPECT_TRUE(c.geom1 == floor || c.geom2 == floor)
          << file << ": modules overlap at the start: " << mj_id2name(m, mjOBJ_GEOM, c.geom1) << " / "
          << mj_id2name(m, mjOBJ_GEOM, c.geom2);
      EXPECT_GT(c.dist, -1e-9) << file;
    }
  }
}

TEST(Simulation, ExportedModelLoadsAndModuleOrientationsMatchTheFile) {
  for (const char* file : kRobots) {
    const auto r = robot(file);
    const Mjcf mjcf = generateMjcf(*r, {});
    mjModel* m = compileMjcf(mjcf, file);
    mjData* d = mj_makeData(m);
    mj_forward(m, d);
    for (const auto& module : r->modules()) {
      const int body = mj_name2id(m, mjOBJ_BODY, moduleBodyName(module.index).c_str());
      ASSERT_GE(body, 0);
      const Rotation expected = module.orientation.rotation();
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          EXPECT_NEAR(d->xmat[9 * body + 3 * i + j], expected.m[i][j], 1e-9) << file << " module " << module.index;
    }
    mj_deleteData(d);
    mj_deleteModel(m);
  }
}

TEST(Simulation, BoltedModulesArePlacedOneModuleApart) {
  const auto model = MujocoModel::build(robot("kusanagi-2.xml"), {});
  MujocoSimulation sim(model);
  const auto poses = sim.modulePoses();
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_NEAR(poses[1].position[1] - poses[0].position[1], 0.0826, 1e-12);
}

TEST(Simulation, ServoSpeedLimitBinds) {
  SimulationSettings s;
  const auto model = MujocoModel::build(robot("kusanagi-2.xml"), s);
  MujocoSimulation sim(model);
  const std::vector<double> targets = {0.0, 80.0};
  sim.setJointTargets(targets);
  double peak = 0;
  double reached = -1;
  const long steps = static_cast<long>(1.0 / s.timestep);
  for (long k = 0; k < steps; ++k) {
    sim.step(1);
    peak = std::max(peak, std::abs(sim.jointSpeeds()[1]));
    if (reached < 0 && sim.jointAngles()[1] > 75.0) reached = sim.time();
  }
  EXPECT_LE(peak, s.speedLimit * 1.01);
  EXPECT_GE(peak, s.speedLimit * 0.9);  // it really runs at its top speed
  // 75° at 4.5 rad/s cannot take less than 0.29 s.
  EXPECT_GE(reached, 75.0 * std::numbers::pi / 180.0 / s.speedLimit);
  EXPECT_NEAR(sim.jointAngles()[1], 80.0, 2.0);
}

TEST(Simulation, ServoTorqueLimitBinds) {
  // A 60° step asks for velocity gain × top speed = 0.9 N·m: more than the default 0.4 N·m stall
  // torque, and far more than a weak 0.05 N·m servo has.
  for (double limit : {SimulationSettings{}.torqueLimit, 0.05}) {
    SimulationSettings s;
    s.torqueLimit = limit;
    const auto model = MujocoModel::build(robot("kusanagi-2.xml"), s);
    MujocoSimulation sim(model);
    const std::vector<double> targets = {0.0, 60.0};
    sim.setJointTargets(targets);
    double peakTorque = 0;
    for (int k = 0; k < 200; ++k) {
      sim.step(1);
      peakTorque = std::max(peakTorque, std::abs(sim.jointTorques()[1]));
    }
    EXPECT_DOUBLE_EQ(peakTorque, limit);
  }
  EXPECT_EQ(SimulationSettings{}.torqueLimit, 0.4);  // docs/spec.md §2: the Futaba S3003's
}

TEST(Simulation, MujocoRejectionsBecomeOurErrors) {
  const auto cwd = std::filesystem::current_path();
  EXPECT_CONTAINS(
      errorOf([] { compileMjcf("<mujoco><worldbody><body><geom type='box'/></body></worldbody></mujoco>", "bad"); }),
      "bad: MuJoCo rejected the generated model: ");
  EXPECT_CONTAINS(
      errorOf([] { compileMjcf("<mujoco><worldbody><geom type='nonsense'/></worldbody></mujoco>", "bad.xml"); }),
      "bad.xml: MuJoCo rejected the generated model: ");
  EXPECT_FALSE(std::filesystem::exists(cwd / "MUJOCO_LOG.TXT"));
}

TEST(Simulation, UnstableSettingsAreAnError) {
  SimulationSettings s;
  s.timestep = 0.01;
  s.contactTimeConstant = 0.02;
  s.positionGain = 10000;
  s.velocityGain = 100;
  s.armature = 0;
  s.servoLoop = ServoLoop::Explicit;  // the implicit loop keeps even these gains stable
  const auto r = robot("kusanagi-2.xml");
  Genotype g;
  g.modules = {{60, 0, 0}, {60, 0, 120}};
  g.frequency = 1.0;
  EXPECT_CONTAINS(errorOf([&] { runOpenLoop(r, g, 2.0, s); }), "the simulation became unstable near t = ");
}

TEST(Settings, RangesAreChecked) {
  SimulationSettings s;
  s.timestep = 0.1;
  EXPECT_CONTAINS(errorOf([&] { s.validate(); }), "timestep 0.1 s is out of range [1e-05, 0.01] s");
  s = {};
  s.friction = -1;
  EXPECT_CONTAINS(errorOf([&] { s.validate(); }), "friction -1 is out of range [0, 10]");
  s = {};
  s.timestep = 0.004;
  s.contactTimeConstant = 0.005;
  EXPECT_CONTAINS(errorOf([&] { s.validate(); }),
                  "contact time constant 0.005 s must be at least twice the timestep (0.004 s)");
  EXPECT_EQ(errorOf([] { SimulationSettings{}.validate(); }), "no error");
}

TEST(Runner, RejectsBadTimes) {
  const auto r = robot("kusanagi-2.xml");
  EXPECT_CONTAINS(errorOf([&] { runOpenLoop(r, still(2), 0.0); }), "the run time must be positive, got 0 s");
  EXPECT_CONTAINS(errorOf([&] { runOpenLoop(r, still(2), -1.0); }), "the run time must be positive, got -1 s");
}

}  // namespace
}  // namespace hormodular

namespace hormodular {
namespace {

TEST(Settings, PresetsKeepRoundOneSelectable) {
  const SimulationSettings round1 = *physicsPreset("round1");
  EXPECT_EQ(round1.timestep, 0.002);
  EXPECT_EQ(round1.servoLoop, ServoLoop::Explicit);
  EXPECT_EQ(round1.contactPairs, ContactPairs::Broadphase);
  EXPECT_EQ(*physicsPreset("default"), SimulationSettings{});
  EXPECT_FALSE(physicsPreset("round2").has_value());
}

TEST(Settings, FilesCarryTheNewKeysBothWays) {
  const auto file =
      std::filesystem::temp_directory_path() / ("hormodular-settings-" + std::to_string(::getpid()) + ".json");
  SimulationSettings s = *physicsPreset("round1");
  s.friction = 0.7;
  {
    std::ofstream out(file);
    out << settingsToJson(s);
  }
  EXPECT_EQ(readSettingsFile(file), s);
  {
    std::ofstream out(file);
    out << "{\"contact_pairs\": \"everything\"}";
  }
  EXPECT_CONTAINS(errorOf([&] { readSettingsFile(file); }), "\"contact_pairs\" must be \"broadphase\" or \"auto\"");
  std::filesystem::remove(file);
}

TEST(Simulation, AdvancingByLessThanAStepIsAnError) {
  MujocoSimulation sim(MujocoModel::build(
      loadRobotFile(std::filesystem::path(HORMODULAR_SOURCE_DIR) / "robots/kusanagi-2.xml").robot, {}));
  EXPECT_CONTAINS(errorOf([&] { sim.advance(0.002); }),  // 5 ms steps
                  "cannot advance by 0.002 s: not a whole number of 0.005 s timesteps");
  sim.advance(0.01);
  EXPECT_EQ(sim.stepCount(), 2);
}

}  // namespace
}  // namespace hormodular
