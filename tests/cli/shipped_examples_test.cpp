// SPDX-License-Identifier: GPL-3.0-or-later
// What the project ships as an example runs as its documentation says: every scenario in scenarios/
// on the robot it is written for (a new file there without an entry here fails the test).
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "cli/cli_runner.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

struct ScenarioRun {
  std::string robot;
  std::vector<std::string> gaitFolders;
  double seconds;
};

// The robot and gait folders each shipped scenario is described with (docs/hormones.md).
const std::map<std::string, ScenarioRun> kScenarios = {
    {"tripod-loses-tail.txt", {"multidof-7-tripod.xml", {"gaits/tree", "gaits/reconfiguration"}, 14}},
    {"move-tail-tip.txt", {"multidof-7-tripod.xml", {"gaits/tree", "gaits/reconfiguration"}, 8}},
};

TEST(ShippedExamples, EveryScenarioRunsOnItsRobotAndEveryChangeIsRediscovered) {
  std::set<std::string> shipped, listed;
  for (const auto& entry : std::filesystem::directory_iterator(kSource / "scenarios"))
    shipped.insert(entry.path().filename().string());
  for (const auto& [file, run] : kScenarios) listed.insert(file);
  EXPECT_EQ(shipped, listed) << "every file in scenarios/ needs its robot in kScenarios";
  for (const auto& [file, run] : kScenarios) {
    SCOPED_TRACE(file);
    std::string gaits;
    for (const auto& folder : run.gaitFolders) gaits += " --gaits " + (kSource / folder).string();
    const auto r =
        testing::runCli("simulate " + (kSource / "robots" / run.robot).string() + gaits + " --scenario " +
                        (kSource / "scenarios" / file).string() + " --time " + std::to_string(run.seconds) + " --json");
    ASSERT_EQ(r.exitCode, 0) << r.out;
    const auto report = nlohmann::json::parse(r.out);
    ASSERT_FALSE(report["events"].empty());
    for (const auto& event : report["events"]) {
      EXPECT_TRUE(event["noticed_step"].is_number()) << event.dump();
      EXPECT_TRUE(event["rediscovered_step"].is_number()) << event.dump();
    }
    EXPECT_GT(report["speed_cm_s"].get<double>(), 0.5);
  }
}

}  // namespace
}  // namespace hormodular
