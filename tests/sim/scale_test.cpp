// SPDX-License-Identifier: GPL-3.0-or-later
// Robots of any size simulate: no fixed contact or nesting limits, the kinematic tree rooted at the
// centre, and results that do not depend on how the model was built (capacity, rooting, pairs).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <filesystem>

#include "gait/travelling_wave.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/sim/mjcf.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "test_names.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

RunResult runWave(MujocoSimulation& sim, double seconds, std::vector<std::array<double, 3>>* centres = nullptr) {
  OpenLoopController controller(travellingWaveGait(sim.jointCount()));
  RunOptions options;
  options.duration = seconds;
  if (centres) {
    options.samplePeriod = 0.1;
    options.sample = [&](double, const RobotBackend&) { centres->push_back(sim.centre()); };
  }
  return runController(sim, controller, options);
}

bool finite(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

TEST(Scale, ATreeOf200ModulesSimulatesOneSecond) {
  const auto robot = randomTree(200, 1, cad::defaultModule());
  MujocoSimulation sim(MujocoModel::build(robot, {}));
  const RunResult result = runWave(sim, 1.0);
  EXPECT_NEAR(result.simulatedTime, 1.0, 1e-9);
  EXPECT_TRUE(std::isfinite(*result.distance));
  EXPECT_TRUE(finite(sim.centre()));
  EXPECT_GT(sim.centre()[2], 0.0);  // still above the floor
}

TEST(Scale, ASnakeOf100ModulesSimulatesOneSecond) {
  // 100 modules end to end nest 200 bodies deep from module 0 and 100 from the centre: more than
  // one XML file may hold, so the model comes in parts.
  const auto robot = snake(100);
  const auto model = MujocoModel::build(robot, {});
  EXPECT_FALSE(model->mjcf().parts.empty());
  EXPECT_EQ(kinematicRoot(*robot), 49);
  MujocoSimulation sim(model);
  const RunResult result = runWave(sim, 1.0);
  EXPECT_TRUE(std::isfinite(*result.distance));
  EXPECT_GT(*result.distance, 0.0);  // the wave moves it
  for (double angle : sim.jointAngles()) EXPECT_LE(std::abs(angle), 95.0);
}

TEST(Scale, BuffersGrowInsteadOfRunningOutAndTheResultIsTheSame) {
  // A snake lying flat touches the floor with every box: far more contacts than room for 2.
  const auto robot = snake(12);
  const auto roomy = MujocoModel::build(robot, {});
  const auto cramped = MujocoModel::build(robot, {}, ContactCapacity{2, 8});
  MujocoSimulation a(roomy), b(cramped);
  std::vector<std::array<double, 3>> ca, cb;
  runWave(a, 2.0, &ca);
  runWave(b, 2.0, &cb);
  EXPECT_GT(b.model().capacity().contacts, 2);  // it grew
  EXPECT_GT(b.data()->ncon, 2);
  ASSERT_EQ(ca.size(), cb.size());
  for (size_t i = 0; i < ca.size(); ++i) EXPECT_EQ(ca[i], cb[i]) << "sample " << i;  // bit for bit
  EXPECT_EQ(a.jointAngles(), b.jointAngles());
}

// The listed pairs are exactly the pairs MuJoCo's broad phase may find: every step finds the same
// contacts (the quad's limbs, rigidly bolted to one half of module 0, meet corner to corner and
// must not be paired).
class ListedPairs : public ::testing::TestWithParam<const char*> {};

TEST_P(ListedPairs, FindTheContactsOfTheBroadPhase) {
  const std::string name = GetParam();
  const auto robot = loadRobotFile(kSource / "robots" / (name + ".xml")).robot;
  const Genotype gait = readGenotype(kSource / "gaits/evolved" / (name + ".genotype"), robot->moduleCount(), nullptr);
  SimulationSettings listed, swept;
  swept.contactPairs = ContactPairs::Broadphase;
  const auto listedModel = MujocoModel::build(robot, listed);
  // Only the pairs collide, in every MuJoCo (MuJoCo 3 refuses collision="predefined"), and MuJoCo
  // 2.2.2 skips its broad phase.
  EXPECT_NE(listedModel->mjcf().main.find("contype=\"0\" conaffinity=\"0\""), std::string::npos);
  EXPECT_EQ(listedModel->mjcf().main.find("collision="), std::string::npos);
  EXPECT_EQ(listedModel->model()->opt.collision, mjCOL_PAIR);
  MujocoSimulation a(listedModel), b(MujocoModel::build(robot, swept));
  OpenLoopController controller(gait);
  std::vector<double> targets(static_cast<size_t>(robot->moduleCount()));
  int touching = 0;
  for (int k = 0; k < 1000; ++k) {
    controller.jointTargets(ControlTick{k, k * listed.timestep, listed.timestep}, RobotSensors{}, targets);
    a.setJointTargets(targets);
    b.setJointTargets(targets);
    a.step(1);
    b.step(1);
    ASSERT_EQ(a.data()->ncon, b.data()->ncon) << "step " << k;
    touching += a.data()->ncon;
  }
  EXPECT_GT(touching, 1000);
  for (size_t i = 0; i < 3; ++i) EXPECT_NEAR(a.centre()[i], b.centre()[i], 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Shipped, ListedPairs,
                         ::testing::Values("multidof-7-tripod", "multidof-9-quad", "multidof-11-2"),
                         [](const auto& info) { return hormodular::testing::testName(info.param); });

TEST(Scale, RootingAtTheCentreKeepsModuleZeroWhereItWas) {
  // MultiDof-11-2 is rooted at module 1 (its centre); module 0 still starts where the file puts it,
  // and joints and actuators keep the module order.
  const auto robot = loadRobotFile(kSource / "robots/multidof-11-2.xml").robot;
  EXPECT_EQ(kinematicRoot(*robot), 1);
  const auto model = MujocoModel::build(robot, {});
  MujocoSimulation sim(model);
  const auto poses = sim.modulePoses();
  EXPECT_NEAR(poses[0].position[0], 0.0, 1e-12);
  EXPECT_NEAR(poses[0].position[1], 0.0, 1e-12);
  const mjModel* m = model->model();
  for (int i = 0; i < robot->moduleCount(); ++i) {
    EXPECT_EQ(model->joints()[static_cast<size_t>(i)].actuator, i);
    EXPECT_EQ(m->actuator_trnid[2 * i], mj_name2id(m, mjOBJ_JOINT, jointName(i).c_str()));
  }
  EXPECT_EQ(m->body_parentid[model->rootBody()], 0);  // the root hangs from the world
}

TEST(Scale, GeneratedRobotsAreDeterministicAndValid) {
  const auto a = randomTree(50, 7, cad::defaultModule()), b = randomTree(50, 7, cad::defaultModule()),
             c = randomTree(50, 8, cad::defaultModule());
  ASSERT_EQ(a->moduleCount(), 50);
  bool same = true, differs = false;
  for (int i = 0; i < 50; ++i) {
    same = same && a->module(i).orientation == b->module(i).orientation && a->module(i).localId == b->module(i).localId;
    differs = differs || a->module(i).localId != c->module(i).localId;
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
  EXPECT_EQ(snake(3)->module(1).usedConnectors(), 2);
}

}  // namespace
}  // namespace hormodular
