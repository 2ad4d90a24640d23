// SPDX-License-Identifier: GPL-3.0-or-later
// `--gait-model rule:FILE` on every command that runs the modules: simulate, render, view, drive
// and discover; what each module runs is what the rule gives its place (issue 37).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "cli/cli_runner.hpp"
#include "hormodular/gait/rule_places.hpp"
#include "hormodular/topology/robot_description.hpp"
#include "required_tools.hpp"

namespace hormodular {
namespace {

using testing::CliResult;
using testing::quoted;
using testing::readAll;
using testing::runCli;
using testing::runShell;

const std::string kSource = HORMODULAR_SOURCE_DIR;
const std::string kTripod = kSource + "/robots/multidof-7-tripod.xml";
const std::string kShippedRuleFile = kSource + "/gaits/default-rule.txt";

// A rule of two hidden units with weights drawn from a seed: not the travelling wave, so every
// module's parameters depend on its place.
ModuleRule drawnRule(std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::normal_distribution<double> weight(0, 0.6);
  std::vector<double> p(static_cast<size_t>(ModuleRule::parameterCount(2)));
  for (double& w : p) w = weight(random);
  return ModuleRule::fromParameters(2, p);
}

class RuleOnTheCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ruleFile_ = (dir_.path() / "drawn.txt").string();
    testing::writeAll(ruleFile_, rule_.text("drawn from seed 7"));
  }
  // stdout alone (notes go to stderr), as JSON.
  static nlohmann::json json(const std::string& args) {
    const CliResult r = runShell("(" + quoted(HORMODULAR_BINARY) + " " + args + " 2>/dev/null)");
    EXPECT_EQ(r.exitCode, 0) << args << "\n" << r.out;
    return nlohmann::json::parse(r.out);
  }
  std::string spec() const { return " --gait-model rule:" + ruleFile_; }
  testing::TempDir dir_{"hormodular-rule-cli"};
  ModuleRule rule_ = drawnRule(7);
  std::string ruleFile_;
};

double turnsApart(double a, double b) {
  const double d = std::fmod(std::fabs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

// discover shows every module's parameters from the rule, no gait folder needed: A and O the
// rule's at its place, the phase its parent's plus its lag (1/65536 turn per hop on the wire).
TEST_F(RuleOnTheCli, DiscoverGivesEachModuleTheRulesParametersAtItsPlace) {
  const std::string tree = (dir_.path() / "tree.xml").string();
  ASSERT_EQ(runCli("generate-robot --tree 14 --seed 3 -o " + tree).exitCode, 0);
  for (const std::string& robotFile : {kTripod, tree}) {
    SCOPED_TRACE(robotFile);
    const nlohmann::json j = json("discover " + robotFile + spec() + " --json");
    EXPECT_EQ(j["gait_model"], "rule:" + ruleFile_);
    const RobotPtr robot = loadRobotFile(robotFile).robot;
    int root = -1;
    for (const auto& m : j["modules"])
      if (m["rule_place"]["root"] == true) root = m["index"];
    ASSERT_GE(root, 0);
    const std::vector<RulePlace> places = rulePlacesOf(*robot, root);
    // Each module's phase from its parent's: walk the tree from the root.
    std::vector<double> phase(places.size(), 0);
    std::vector<int> depth(places.size(), 0);
    std::vector<int> order{root};
    for (size_t k = 0; k < order.size(); ++k)
      for (const auto& c : robot->module(order[k]).connections)
        if (c && c->module != root && depth[static_cast<size_t>(c->module)] == 0) {
          const auto child = static_cast<size_t>(c->module);
          depth[child] = depth[static_cast<size_t>(order[k])] + 1;
          phase[child] = phase[static_cast<size_t>(order[k])] + rule_.evaluate(places[child]).lagDeg;
          order.push_back(c->module);
        }
    ASSERT_EQ(order.size(), places.size());
    for (size_t i = 0; i < places.size(); ++i) {
      const auto& params = j["modules"][i]["parameters"];
      ASSERT_EQ(params.size(), 4u) << "module " << i;
      const RuleOutputs out = rule_.evaluate(places[i]);
      EXPECT_NEAR(params[0].get<double>(), out.amplitudeDeg, 1e-9) << "module " << i;
      EXPECT_NEAR(params[1].get<double>(), out.offsetDeg, 1e-9) << "module " << i;
      EXPECT_LT(turnsApart(params[2].get<double>(), phase[i]), 0.003 * (depth[i] + 1)) << "module " << i;
      EXPECT_DOUBLE_EQ(params[3].get<double>(), rule_.frequencyHz());
      EXPECT_EQ(j["modules"][i]["rule_place"]["children"], places[i].children);
      EXPECT_EQ(j["modules"][i]["rule_place"]["subtree_height"], places[i].subtreeHeight);
      EXPECT_EQ(j["modules"][i]["rule_place"]["rest_height"], places[i].restHeight);
    }
  }
  const CliResult table = runCli("discover " + kTripod + spec());
  ASSERT_EQ(table.exitCode, 0) << table.out;
  EXPECT_NE(table.out.find("A O Phi f"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("rule         every module's parameters from rule:" + ruleFile_ + " (2 hidden units)"),
            std::string::npos)
      << table.out;
}

// simulate runs the rule in every module on the cpg oscillator, whatever gait tables the robot
// file names; --json says so per module, with each module's place.
TEST_F(RuleOnTheCli, SimulateRunsTheRuleInEveryModuleAndReportsTheirPlaces) {
  const nlohmann::json j = json("simulate " + kTripod + spec() + " --time 2 --json");
  EXPECT_EQ(j["gait_model"], "rule:" + ruleFile_);
  EXPECT_EQ(j["protocol"], "tree");
  EXPECT_EQ(j["configuration_has_gait"], true);
  ASSERT_EQ(j["modules"].size(), 7u);
  int roots = 0;
  for (const auto& m : j["modules"]) {
    EXPECT_EQ(m["gait"], "rule") << m;
    ASSERT_TRUE(m.contains("rule_place")) << m;
    const auto& place = m["rule_place"];
    for (const char* key : {"root", "children", "subtree_height", "rest_height", "parent_connector", "own_connector",
                            "rotation", "orientation"})
      EXPECT_TRUE(place.contains(key)) << key;
    roots += place["root"] == true;
    EXPECT_EQ(place["parent_connector"].is_null(), place["root"] == true) << m;
  }
  EXPECT_EQ(roots, 1);
  // The table of the console report says it too.
  const CliResult r = runCli("simulate " + kTripod + spec() + " --time 1");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("rule:" + ruleFile_ + " gait model"), std::string::npos) << r.out;
}

// The shipped rule as a file runs exactly what the default gait runs on the cpg oscillator.
TEST_F(RuleOnTheCli, TheShippedRuleFileWalksAsTheDefaultGaitOnCpg) {
  const std::string snake = (dir_.path() / "snake-6.xml").string();
  ASSERT_EQ(runCli("generate-robot --snake 6 -o " + snake).exitCode, 0);
  const nlohmann::json asDefault = json("simulate " + snake + " --gait-model cpg --time 5 --json");
  const nlohmann::json asRule =
      json("simulate " + snake + " --gait-model rule:" + kShippedRuleFile + " --time 5 --json");
  EXPECT_EQ(asDefault["modules"][0]["gait"], "default");
  EXPECT_EQ(asRule["modules"][0]["gait"], "rule");
  EXPECT_EQ(asRule["distance_m"], asDefault["distance_m"]);
  EXPECT_GT(asRule["distance_m"].get<double>(), 0.05);
}

TEST_F(RuleOnTheCli, RenderDrawsARulesGaitAndItsStripIsOneOfItsPeriods) {
  const std::string strip = (dir_.path() / "strip.png").string();
  const CliResult r = runCli("render " + kTripod + spec() + " --time 2 --strip 3 --size 64x48 -o " + strip);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_GT(std::filesystem::file_size(strip), 500u);
  // The strip needs one period of the rule's frequency in the run.
  const double period = 1 / rule_.frequencyHz();
  const CliResult tooShort = runCli("render " + kTripod + spec() + " --time " + std::to_string(period / 3) +
                                    " --strip 3 --size 64x48 -o " + (dir_.path() / "short.png").string());
  EXPECT_EQ(tooShort.exitCode, 1);
  EXPECT_NE(tooShort.out.find("at least one gait period"), std::string::npos) << tooShort.out;
}

// Headless, view reads its options and the rule before it looks for a display.
TEST_F(RuleOnTheCli, ViewWithoutADisplayTakesTheRuleThenAsksForADisplay) {
  const std::string headless = "env -u DISPLAY -u WAYLAND_DISPLAY " + quoted(HORMODULAR_BINARY) + " view " + kTripod;
  CliResult r = runShell(headless + spec());
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("no display"), std::string::npos) << r.out;
  r = runShell(headless + " --gait-model rule:" + ruleFile_ + ".missing");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("error: --gait-model rule:" + ruleFile_ + ".missing: no such rule file"), std::string::npos)
      << r.out;
}

// drive runs the rule in the hormone controller on this computer and streams the joints to an
// emulated board (`hormodular board`).
TEST_F(RuleOnTheCli, DriveStreamsARulesGaitToAnEmulatedBoard) {
  const auto firmware = std::filesystem::path(HORMODULAR_BINARY).parent_path() / "firmware" / "hormodular-master.elf";
  if (runCli("board --help").out.find("--boards") == std::string::npos)
    SKIP_UNLESS_REQUIRED("this build has no emulated board (simavr missing; ./run deps installs it)");
  if (!std::filesystem::exists(firmware))
    SKIP_UNLESS_REQUIRED("no firmware at " << firmware << " (avr-gcc missing; ./run deps installs it)");
  const std::string out = (dir_.path() / "board.txt").string();
  const pid_t child = ::fork();
  if (child == 0) {
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 2);
    ::execl(HORMODULAR_BINARY, HORMODULAR_BINARY, "board", "--seconds", "30", nullptr);
    ::_exit(127);
  }
  std::string pty;
  for (int i = 0; i < 400 && pty.empty(); ++i) {
    ::usleep(10000);
    const std::string text = readAll(out);
    if (text.find('\n') != std::string::npos) pty = text.substr(0, text.find('\n'));
  }
  ASSERT_FALSE(pty.empty()) << "the board printed no pty";
  const CliResult r = runCli("drive " + kTripod + " --port " + pty + spec() + " --time 1");
  ::kill(child, SIGINT);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("sent         500 frames"), std::string::npos) << r.out;
  // Every module of the tripod's table runs the rule.
  size_t rules = 0;
  for (size_t at = r.out.find(" rule\n"); at != std::string::npos; at = r.out.find(" rule\n", at + 1)) ++rules;
  EXPECT_EQ(rules, 7u) << r.out;
}

// --help of every command that runs the modules names rule:FILE.
TEST(RuleOnTheCliHelp, EveryRunCommandsHelpNamesRuleFile) {
  for (const char* command : {"simulate", "render", "view", "drive", "discover"}) {
    const CliResult r = runCli(std::string(command) + " --help");
    EXPECT_NE(r.out.find("rule:FILE: a learned module rule"), std::string::npos) << command << "\n" << r.out;
  }
}

}  // namespace
}  // namespace hormodular
