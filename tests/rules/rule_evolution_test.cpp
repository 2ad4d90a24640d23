// SPDX-License-Identifier: GPL-3.0-or-later
// Rule training end to end (docs/gaits.md "A learned rule"): the run folder, the best rule walking
// at its logged fitness, the same result whatever the workers, resuming after kill -9, and bad input.
#include "rules/rule_evolution.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "cli/cli_runner.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/error.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "hormodular/topology/robot_writer.hpp"

namespace hormodular {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::quoted;
using testing::readAll;
using testing::runCli;
using testing::runShell;
using testing::TempDir;
using testing::writeAll;

// Small enough for a test: three trees of 3 to 5 modules walking 2 s each.
const std::string kTinyRun =
    " --random-bodies 3:3:5:4 --random-test-bodies 2:3:5:9 --hidden 2 --population 5 --generations 3 --eval-time 2 "
    "--no-plot";

RuleEvolutionConfig tinyConfig() {
  RuleEvolutionConfig c;
  c.randomBodies = parseRandomBodies("3:3:5:4", "test");
  c.randomTestBodies = parseRandomBodies("2:3:5:9", "test");
  c.hidden = 2;
  c.population = 5;
  c.generations = 3;
  c.evaluationTime = 2;
  return c;
}

// log.csv without its wall-time column: what a run computed.
std::string computedLog(const fs::path& folder) {
  std::istringstream in(readAll(folder / "log.csv"));
  std::string out;
  for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

TEST(RandomBodies, SpreadSizesAndNameTheirTreeSeeds) {
  const RandomBodies b = parseRandomBodies("5:5:20:2", "--random-bodies");
  EXPECT_EQ(b.modules(0), 5);
  EXPECT_EQ(b.modules(4), 20);
  EXPECT_EQ(b.treeSeed(3), 2003u);
  EXPECT_EQ(b.spec(), "5:5:20:2");
  const RuleBody body = randomRuleBody(b, 1, "train");
  EXPECT_EQ(body.name, "train-02-9m");
  EXPECT_EQ(body.xml, robotXml(*randomTree(9, 2001, cad::defaultModule())));  // generate-robot --tree 9 --seed 2001
  for (const char* bad : {"5:5:20", "5:5:20:1:1", "0:5:20:1", "5:20:5:1", "5:0:9:1", "5:5:251:1", "nan:5:9:1",
                          "5:5:9:-1", "5:5:9:1.5", "5:5:9:", ""}) {
    try {
      parseRandomBodies(bad, "--random-bodies");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--random-bodies", 0), 0u) << e.what();
    }
  }
}

TEST(ShippedRules, TheTravellingWaveFileIsRoundThreesDefaultGait) {
  const ModuleRule file = ModuleRule::load(fs::path(HORMODULAR_SOURCE_DIR) / "gaits" / "travelling-wave-rule.txt");
  const ModuleRule wave = travellingWaveRule();
  ASSERT_EQ(file.hidden(), 0);
  for (size_t i = 0; i < wave.parameters().size(); ++i)
    EXPECT_NEAR(file.parameters()[i], wave.parameters()[i], 1e-15) << i;
  // The shipped default gait's file reads, and is what the program runs.
  EXPECT_EQ(ModuleRule::load(fs::path(HORMODULAR_SOURCE_DIR) / "gaits" / "default-rule.txt"), *shippedRule());
}

TEST(RuleEvolution, TheBestRuleWalksAtItsFitnessAndIsTheBestSeen) {
  TempDir dir;
  auto run = RuleEvolution::create(dir.path() / "run", tinyConfig(), false, 2);
  run.run();
  const auto& log = run.log();
  ASSERT_EQ(log.size(), 4u);
  EXPECT_EQ(log[0].generation, 0u);
  double bestSeen = log[0].best;
  for (const auto& r : log) {
    bestSeen = std::max(bestSeen, r.best);
    EXPECT_LE(r.worst, r.median);
    EXPECT_LE(r.median, r.best);
    EXPECT_FALSE(std::isnan(r.testMean));
  }
  EXPECT_DOUBLE_EQ(run.bestFitness() * 100, bestSeen);
  // What the folder holds is what the run found: the best rule, walked again, gives its fitness.
  const ModuleRule best = ModuleRule::load(dir.path() / "run" / "best.rule");
  EXPECT_EQ(best, run.best());
  EXPECT_EQ(aggregateSpeeds(ruleSpeeds(run.trainingBodies(), best, 2, 1), RuleAggregate::Mean), run.bestFitness());
  EXPECT_EQ(ModuleRule::load(dir.path() / "run" / "start.rule"), ModuleRule::fromParameters(2, [] {
              ModuleRule wide(2);
              auto p = wide.parameters();
              const ModuleRule wave = travellingWaveRule();
              const auto& s = wave.parameters();
              p[0] = s[0];
              for (int o = 0; o < kRuleOutputCount; ++o)
                for (int i = 0; i < kRuleInputCount + 1; ++i)
                  p[1 + 2 * (kRuleInputCount + 1) + o * (2 + kRuleInputCount + 1) + 2 + i] =
                      s[1 + o * (kRuleInputCount + 1) + i];
              return p;
            }()));
  for (const auto& b : run.trainingBodies()) EXPECT_TRUE(fs::exists(dir.path() / "run" / "bodies" / (b.name + ".xml")));
}

TEST(RuleEvolution, TheResultDoesNotDependOnTheWorkers) {
  TempDir dir;
  auto one = RuleEvolution::create(dir.path() / "one", tinyConfig(), false, 1);
  one.run();
  auto three = RuleEvolution::create(dir.path() / "three", tinyConfig(), false, 3);
  three.run();
  EXPECT_EQ(readAll(dir.path() / "one" / "best.rule"), readAll(dir.path() / "three" / "best.rule"));
  EXPECT_EQ(computedLog(dir.path() / "one"), computedLog(dir.path() / "three"));
}

TEST(RuleEvolution, ResumesAfterKill9ToTheSameResult) {
  TempDir dir;
  const CliResult whole = runCli("evolve-rule --out " + quoted((dir.path() / "whole").string()) + kTinyRun);
  ASSERT_EQ(whole.exitCode, 0) << whole.out;
  // Killed while writing the bodies, the first checkpoint, and a later generation's files.
  for (int killAt : {3, 14, 21, 30, 37}) {
    const fs::path out = dir.path() / ("killed-" + std::to_string(killAt));
    const CliResult killed =
        runShell("HORMODULAR_TEST_KILL_AT=" + std::to_string(killAt) + " " + quoted(HORMODULAR_BINARY) +
                 " evolve-rule --out " + quoted(out.string()) + kTinyRun + " --workers 2");
    ASSERT_NE(killed.exitCode, 0) << "kill point " << killAt << " was not reached: " << killed.out;
    CliResult resumed = runCli("evolve-rule --resume " + quoted(out.string()) + " --no-plot");
    if (resumed.exitCode != 0 && resumed.out.find("no rule-evolution run there") != std::string::npos) {
      // Killed before run.json: the run never began, so it is started again.
      resumed = runCli("evolve-rule --out " + quoted(out.string()) + kTinyRun);
    }
    ASSERT_EQ(resumed.exitCode, 0) << "kill point " << killAt << ": " << resumed.out;
    EXPECT_EQ(readAll(out / "best.rule"), readAll(dir.path() / "whole" / "best.rule")) << "kill point " << killAt;
    EXPECT_EQ(computedLog(out), computedLog(dir.path() / "whole")) << "kill point " << killAt;
  }
}

TEST(RuleEvolution, ResumeTakesMoreGenerationsAndRefusesOtherOptions) {
  TempDir dir;
  const std::string out = quoted((dir.path() / "run").string());
  ASSERT_EQ(runCli("evolve-rule --out " + out + kTinyRun).exitCode, 0);
  const CliResult more = runCli("evolve-rule --resume " + out + " --generations 4 --no-plot");
  ASSERT_EQ(more.exitCode, 0) << more.out;
  EXPECT_NE(readAll(dir.path() / "run" / "log.csv").find("\n4,"), std::string::npos);
  const CliResult fewer = runCli("evolve-rule --resume " + out + " --generations 2");
  EXPECT_EQ(fewer.exitCode, 1);
  EXPECT_NE(fewer.out.find("--generations 2: the run in"), std::string::npos) << fewer.out;
  const CliResult other = runCli("evolve-rule --resume " + out + " --hidden 3");
  EXPECT_EQ(other.exitCode, 1);
  EXPECT_NE(other.out.find("error: --hidden: the run in"), std::string::npos) << other.out;
}

TEST(RuleEvolution, BadInputIsRefusedBeforeAnythingIsWritten) {
  TempDir dir;
  const fs::path robot = dir.path() / "snake.xml";
  ASSERT_EQ(runCli("generate-robot --snake 3 -o " + quoted(robot.string())).exitCode, 0);
  writeAll(dir.path() / "broken.xml", "<robot>");
  writeAll(dir.path() / "bad.rule", "hormodular-rule 2\n");
  const std::string out = " --out " + quoted((dir.path() / "out").string());
  const std::pair<std::string, std::string> cases[] = {
      {"evolve-rule" + out, "no training bodies: give --bodies FILE… or --random-bodies N:MIN:MAX:SEED"},
      {"evolve-rule" + out + " --random-bodies 3:5:4:1", "--random-bodies: MIN 5 is above MAX 4"},
      {"evolve-rule" + out + " --random-bodies 3:5:9", "--random-bodies: \"3:5:9\" is not N:MIN:MAX:SEED"},
      {"evolve-rule" + out + " --bodies " + quoted((dir.path() / "broken.xml").string()), "broken.xml"},
      {"evolve-rule" + out + " --bodies " + quoted(robot.string()) + " --aggregate mode",
       "--aggregate: \"mode\" is not an aggregate (mean, min or median)"},
      {"evolve-rule" + out + " --bodies " + quoted(robot.string()) + " --from " +
           quoted((dir.path() / "bad.rule").string()),
       "bad.rule:1: \"hormodular-rule 2\": this hormodular reads rules of version 1"},
      {"evolve-rule --bodies " + quoted(robot.string()), "give --out DIR for a new run, or --resume DIR"},
      {"evolve-rule --resume " + quoted(dir.path().string()), "no rule-evolution run there"},
  };
  for (const auto& [command, expected] : cases) {
    const CliResult r = runCli(command);
    EXPECT_EQ(r.exitCode, 1) << command << "\n" << r.out;
    EXPECT_NE(r.out.find(expected), std::string::npos) << command << "\n" << r.out;
    EXPECT_FALSE(fs::exists(dir.path() / "out")) << command;
  }
  // A folder holding files of its own is never written into.
  fs::create_directories(dir.path() / "theirs");
  writeAll(dir.path() / "theirs" / "notes.txt", "mine");
  const CliResult theirs = runCli("evolve-rule --out " + quoted((dir.path() / "theirs").string()) + kTinyRun);
  EXPECT_EQ(theirs.exitCode, 1);
  EXPECT_NE(theirs.out.find("holds notes.txt, which no rule-evolution run wrote"), std::string::npos) << theirs.out;
  EXPECT_EQ(fs::directory_iterator(dir.path() / "theirs")->path().filename(), "notes.txt");
}

TEST(RuleEvolution, ATestBodyThatIsAlsoATrainingBodyIsWarnedAbout) {
  TempDir dir;
  const fs::path robot = dir.path() / "snake.xml";
  ASSERT_EQ(runCli("generate-robot --snake 3 -o " + quoted(robot.string())).exitCode, 0);
  const CliResult r =
      runCli("evolve-rule --out " + quoted((dir.path() / "run").string()) + " --bodies " + quoted(robot.string()) +
             " --test-bodies " + quoted(robot.string()) + " --population 5 --generations 1 --eval-time 1 --no-plot");
  EXPECT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("warning: test body snake is also training body snake"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace hormodular
