// SPDX-License-Identifier: GPL-3.0-or-later
// docs/gaits.md's goal for the cpg gait model, in physics: on clocks off by up to 1 % (10000 ppm),
// from random phases with 10 % of the hormones lost, a shipped gait keeps >= 95 % of its lock-step
// speed over the documented 300 s (bench/cpg-drift.sh part 2), while the same table run as the
// sinusoid falls apart under the same clocks (so the drift is really there). Each run is about a CPU
// second of the tripod's physics.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cli_runner.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

constexpr double kKeptGoal = 0.95;  // docs/gaits.md: >= 95 % of the lock-step speed
constexpr const char* kDriftingClocks = " --random-phase --drift-ppm 10000 --loss 0.1";

double speed(const std::string& robot, const std::string& model, const std::string& transport) {
  const auto r =
      testing::runCli("simulate " + (kSource / "robots" / (robot + ".xml")).string() + " --gaits " +
                      (kSource / "gaits/tree").string() + " --gait-model " + model + " --time 300 --json" + transport);
  EXPECT_EQ(r.exitCode, 0) << r.out;
  if (r.exitCode != 0) return 0;
  return nlohmann::json::parse(r.out)["speed_cm_s"].get<double>();
}

class CpgOnDriftingClocks : public ::testing::TestWithParam<std::string> {};

TEST_P(CpgOnDriftingClocks, KeepsNinetyFivePercentOfItsLockStepSpeedOver300s) {
  const std::string robot = GetParam();
  const double lockStep = speed(robot, "cpg", "");
  ASSERT_GT(lockStep, 5.0);  // it walks
  const double drifting = speed(robot, "cpg", kDriftingClocks);
  EXPECT_GE(drifting, kKeptGoal * lockStep) << robot << ": lock step " << lockStep << " cm/s, drifting " << drifting;
  RecordProperty("kept_percent", std::to_string(100 * drifting / lockStep));
  // The sinusoid has nothing that pulls its phases together: on the same clocks its gait falls apart.
  const double sinusoid = speed(robot, "sinusoid", kDriftingClocks);
  EXPECT_LT(sinusoid, 0.5 * lockStep) << robot << ": the sinusoid on drifting clocks " << sinusoid << " cm/s";
}

// The robots docs/gaits.md states the goal for (MultiDof-11-2's tree gait is chaotic in our physics:
// its percentages measure the start, not the drift).
INSTANTIATE_TEST_SUITE_P(ShippedGaits, CpgOnDriftingClocks,
                         ::testing::Values("multidof-7-tripod", "multidof-9-quad", "walker-6"),
                         [](const ::testing::TestParamInfo<std::string>& robot) {
                           std::string name = robot.param;
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

}  // namespace
}  // namespace hormodular
