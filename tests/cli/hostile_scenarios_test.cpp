// SPDX-License-Identifier: GPL-3.0-or-later
// Scenarios and concurrent runs as a hostile user meets them (issue 23, classes 3 and 4): the
// report agrees with the run, every event happens or is refused, and an attach never teleports.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/cli_runner.hpp"

namespace hormodular {
namespace {

using testing::CliResult;
using testing::runCli;
using testing::TempDir;

const std::string kSource = HORMODULAR_SOURCE_DIR;
const std::string kTripod = kSource + "/robots/multidof-7-tripod.xml";
const std::string kTreeGaits = kSource + "/gaits/tree";
const std::string kBothGaits = " --gaits " + kTreeGaits + " --gaits " + kSource + "/gaits/reconfiguration";

// Writes `text` as a scenario file and simulates the tripod with it.
struct ScenarioRun {
  TempDir dir{"hormodular-hostile-scenario"};
  std::string file = (dir.path() / "s.txt").string();
  explicit ScenarioRun(const std::string& text) { std::ofstream(file) << text; }
  CliResult simulate(const std::string& options, const std::string& gaits = kBothGaits) const {
    return runCli("simulate " + kTripod + gaits + " --scenario " + file + " " + options);
  }
};

// A 2 s run of the scenario `text` exits 1 with "error: FILE" followed by `expected` (":LINE: …").
CliResult expectRefusedAtItsLine(const std::string& text, const std::string& expected) {
  const ScenarioRun s(text);
  const CliResult r = s.simulate("--time 2");
  EXPECT_EQ(r.exitCode, 1) << text << r.out;
  EXPECT_NE(r.out.find("error: " + s.file + expected), std::string::npos) << text << r.out;
  return r;
}

std::vector<std::string> linesOf(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Every hormone lost: the modules never hear each other, each is a lone head. The JSON says the
// configuration was not recognised in this run, like the text's table does.
TEST(HostileScenarios, NoHormoneArrivesAndTheJsonSaysTheConfigurationWasNotFound) {
  const CliResult r = runCli("simulate " + kTripod + " --gaits " + kTreeGaits + " --loss 1 --time 1 --json");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["configuration_recognised"], false) << r.out;
  EXPECT_TRUE(j["configuration"].is_null()) << r.out;
  EXPECT_TRUE(j["configuration_has_gait"].is_null()) << r.out;
  EXPECT_NE(j["message"].get<std::string>().find("did not all find configuration d1bee0075212a031"), std::string::npos)
      << r.out;
  for (const auto& m : j["modules"]) {
    EXPECT_EQ(m["role"], "head");
    ASSERT_TRUE(m["configuration"].is_string()) << m;
    EXPECT_NE(m["configuration"], "d1bee0075212a031") << "each module found only itself";
  }
  // The lossless run of the same robot does recognise it (the field can be true).
  const auto lossless =
      nlohmann::json::parse(runCli("simulate " + kTripod + " --gaits " + kTreeGaits + " --time 1 --json").out);
  EXPECT_EQ(lossless["configuration_recognised"], true);
  EXPECT_EQ(lossless["configuration"], "d1bee0075212a031");
}

// A scenario whose first event comes before discovery completed: the modules never held the
// robot's configuration, and the report says so.
TEST(HostileScenarios, AnEventBeforeDiscoveryCompletedIsNotReportedAsRecognised) {
  const ScenarioRun s("0 detach 0 back\n");
  const CliResult r = s.simulate("--time 1 --json");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["configuration_recognised"], false) << r.out;
  EXPECT_NE(j["message"].get<std::string>().find("did not all find configuration"), std::string::npos) << r.out;
  // An event whose module found no configuration before the end: no claim about its gait either.
  const ScenarioRun early("0 loss 0 right 0.5\n");
  const auto e = nlohmann::json::parse(early.simulate("--time 0.1 --json").out)["events"].at(0);
  EXPECT_TRUE(e["configuration"].is_null()) << e;
  EXPECT_TRUE(e["configuration_has_gait"].is_null()) << e;
}

// The event table's columns are as wide as their longest entry: a long event line never runs
// into the step column.
TEST(HostileScenarios, EventTableColumnsFitALongEventLine) {
  const ScenarioRun s("0.5 loss 0 right 0.25000000000000000000000\n0.5 fail 2 freeze\n");
  const CliResult r = s.simulate("--time 1");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const auto lines = linesOf(r.out);
  size_t header = 0;
  while (header < lines.size() && lines[header].rfind("event ", 0) != 0) ++header;
  ASSERT_LT(header + 2, lines.size()) << r.out;
  const std::string& head = lines[header];
  for (const char* column : {"step", "noticed", "rediscovered", "configuration (module)", "speed before/after"}) {
    const size_t at = head.find(column);
    ASSERT_NE(at, std::string::npos) << column;
    for (size_t row = header + 1; row <= header + 2; ++row) {
      const std::string& line = lines[row];
      ASSERT_GT(line.size(), at) << line;
      EXPECT_EQ(line[at - 1], ' ') << "column " << column << " runs into its neighbour:\n" << head << "\n" << line;
      EXPECT_NE(line[at], ' ') << "column " << column << " does not start under its header:\n" << head << "\n" << line;
    }
  }
  EXPECT_EQ(lines[header + 1].rfind("0.5 loss 0 right 0.25000000000000000000000  ", 0), 0u) << lines[header + 1];
}

// An event the run never reaches is an error naming its line and --time, before the run.
TEST(HostileScenarios, AnEventAtOrAfterTheEndOfTheRunIsAnError) {
  const std::pair<std::string, std::string> cases[] = {
      {"0.5 fail 2 limp\n2 detach 0 back\n", ":2: the event at 2 s would never happen: the run ends at --time 2 s"},
      {"# late\n\n3 detach 0 back\n", ":3: the event at 3 s would never happen: the run ends at --time 2 s"},
      {"1.999 detach 0 back\n",
       ":1: the event at 1.999 s would never happen: the run ends at --time 2 s (its last "
       "control step starts at 1.995 s)"},
  };
  for (const auto& [text, expected] : cases) {
    const CliResult r = expectRefusedAtItsLine(text, expected);
    EXPECT_EQ(r.out.find("distance"), std::string::npos) << "refused before the run:\n" << r.out;
  }
  const ScenarioRun last("1.995 detach 0 back\n");
  EXPECT_EQ(last.simulate("--time 2").exitCode, 0) << "the last control step still takes an event";
}

// attach moves the part of module N: N must be the root of a part detached earlier (the module on
// the far side of its detach), never a module of the part that keeps the robot's centre.
TEST(HostileScenarios, AttachTakesOnlyTheRootOfAPartDetachedEarlier) {
  const std::pair<std::string, std::string> cases[] = {
      {"1 detach 0 back\n1.5 attach 1 right 0 front 0\n",
       ":2: cannot attach module 0: its part holds the robot's centre (module 0)"},
      {"1 detach 0 back\n1.5 attach 5 front 4 front 0\n",
       ":2: cannot attach module 4: it is not the root of its part (module 1, detached on line 1)"},
      {"1 detach 1 back\n1.5 attach 1 right 0 front 0\n",
       ":2: cannot attach module 0: its part holds the robot's centre (module 0)"},
  };
  for (const auto& [text, expected] : cases) expectRefusedAtItsLine(text, expected);
  // Detached by its own connector: module 1 is still the root of the part that left.
  const ScenarioRun own("1 detach 1 back\n1.5 attach 0 back 1 back 1\n");
  EXPECT_EQ(own.simulate("--time 2").exitCode, 0);
}

// An attach that would put its part inside the floor or the robot is refused with the event's
// line: MuJoCo would push the part out and fling the robot, and the flight counted as walking
// (25 cm/s for a tripod that holds still after losing its tail, before this was refused).
TEST(HostileScenarios, APlacementInsideTheFloorOrTheRobotIsRefusedWithItsLine) {
  // The body holds still once the limb is off (no two-limb table, no default gait).
  const std::string treeOnly = " --gaits " + kTreeGaits + " --no-default-gait";
  const std::pair<std::string, std::string> cases[] = {
      {"1 detach 0 back\n3 attach 2 right 1 back 0\n",
       ":2: at t = 3 s this attach would put module 4 inside the floor ("},
      {"1 detach 0 back\n1.5 attach 0 front 1 right 0\n",
       ":2: at t = 1.5 s this attach would put module 4 inside module 2 ("},
  };
  for (const auto& [text, expected] : cases) {
    const ScenarioRun s(text);
    const CliResult r = s.simulate("--time 4", treeOnly);
    EXPECT_EQ(r.exitCode, 1) << text << r.out;
    EXPECT_NE(r.out.find("error: " + s.file + expected), std::string::npos) << text << r.out;
  }
  // Put clear of both, the same limb is bolted on and the robot that holds still stays where it is.
  const ScenarioRun clear("1 detach 0 back\n3 attach 0 back 1 back 1\n");
  const CliResult r = clear.simulate("--time 4 --json", treeOnly);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_LT(j["events"][0]["speed_after_cm_s"].get<double>(), 1.0) << r.out;
}

}  // namespace
}  // namespace hormodular
