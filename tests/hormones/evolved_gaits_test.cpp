// SPDX-License-Identifier: GPL-3.0-or-later
// The shipped evolved gaits walk with the hormone controller at the speeds the README states and
// keep >= 90 % of their open-loop speed (the hormone controller starts the gait 0.5–0.7 s later,
// after discovery; the quad's gait loses 6.6 % to that at the default physics). The simulation is
// deterministic, so the speeds are pinned bit for bit in gaits/evolved/speeds.json, written by the
// program itself:
//   tools/pin-evolved-speeds.sh
// Rerun it (and update the README's table if the rounded figures move) whenever the physics, the
// controller or the gait tables change.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "test_names.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

class EvolvedGait : public ::testing::TestWithParam<const char*> {};

TEST_P(EvolvedGait, WalksAtTheStatedSpeedWithTheHormoneController) {
  const std::string robotName = GetParam();
  const auto stated = nlohmann::json::parse(readTextFile(kSource / "gaits/evolved/speeds.json")).at(robotName);
  const auto robot = loadRobotFile(kSource / "robots" / (robotName + ".xml")).robot;
  ASSERT_EQ(robot->gaitTableFolder()->filename(), "evolved");  // the robot files use them by default
  const auto gaits = std::make_shared<GaitLibrary>(readGaitLibrary(kSource / "gaits/evolved", {}, nullptr));
  checkGaitLibraryCovers(runProtocolDry(robot, {Protocol::thesis(), nullptr}), *gaits, "gaits/evolved");
  const auto model = MujocoModel::build(robot, {});
  RunOptions options;  // as `hormodular simulate` runs by default
  options.duration = stated.at("time_s").get<double>();

  MujocoSimulation hormoneSim(model);
  HormoneController hormones(robot, {Protocol::thesis(), gaits});
  const double hormoneSpeed = 100 * *runController(hormoneSim, hormones, options).speed;
  EXPECT_EQ(hormoneSpeed, stated.at("hormones_cm_s").get<double>())
      << "if the physics changed: tools/pin-evolved-speeds.sh";

  MujocoSimulation openLoopSim(model);
  OpenLoopController openLoop(
      readGenotype(kSource / "gaits/evolved" / (robotName + ".genotype"), robot->moduleCount(), nullptr));
  const double openLoopSpeed = 100 * *runController(openLoopSim, openLoop, options).speed;
  EXPECT_EQ(openLoopSpeed, stated.at("open_loop_cm_s").get<double>())
      << "if the physics changed: tools/pin-evolved-speeds.sh";
  EXPECT_GE(hormoneSpeed, 0.90 * openLoopSpeed);
}

INSTANTIATE_TEST_SUITE_P(Shipped, EvolvedGait,
                         ::testing::Values("multidof-7-tripod", "multidof-9-quad", "multidof-11-2"),
                         [](const auto& info) { return hormodular::testing::testName(info.param); });

}  // namespace
}  // namespace hormodular
