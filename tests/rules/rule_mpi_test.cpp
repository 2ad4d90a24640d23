// SPDX-License-Identifier: GPL-3.0-or-later
// evolve-rule's walks elsewhere: a RuleWalker gets whole generations and the run stays the threads'
// run, and `evolve-rule --mpi` over ranks trains the rule the threads train, resume included.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <sstream>

#include "cli/cli_runner.hpp"
#include "required_tools.hpp"
#include "rules/rule_evolution.hpp"

namespace hormodular {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::quoted;
using testing::readAll;
using testing::runCli;
using testing::runShell;
using testing::TempDir;

// Small enough for a test: two bodies of 3 to 5 modules, one test body, 2 s walks.
const std::string kTinyRun =
    " --random-bodies 2:3:5:1 --random-test-bodies 1:4:4:2 --population 5 --generations 2 --eval-time 2 --hidden 2 "
    "--seed 3 --no-plot";

RuleEvolutionConfig tinyConfig() {
  RuleEvolutionConfig c;
  c.randomBodies = RandomBodies{2, 3, 5, 1};
  c.randomTestBodies = RandomBodies{1, 4, 4, 2};
  c.population = 5;
  c.generations = 2;
  c.evaluationTime = 2;
  c.hidden = 2;
  c.seed = 3;
  return c;
}

// log.csv without its wall times: equal for two runs that trained alike.
std::string logWithoutTimes(const fs::path& folder) {
  std::istringstream in(readAll(folder / "log.csv"));
  std::string line, rows;
  while (std::getline(in, line)) rows += line.substr(0, line.rfind(',')) + "\n";
  return rows;
}

TEST(RuleWalker, GetsWholeGenerationsAndTheRunIsTheThreadsRun) {
  TempDir dir;
  const auto config = tinyConfig();
  std::optional<RuleEvolution> threads(RuleEvolution::create(dir.path() / "threads", config, false, 2));
  threads->run();

  const auto [training, test] = loadRuleBodies(config);
  std::vector<std::pair<RuleBodySet, size_t>> calls;  // the set and the number of rules of each call
  const RuleWalker walker = [&, &training = training, &test = test](const std::vector<ModuleRule>& rules,
                                                                    RuleBodySet set) {
    calls.emplace_back(set, rules.size());
    std::vector<std::vector<double>> speeds;
    for (const auto& rule : rules)
      speeds.push_back(ruleSpeeds(set == RuleBodySet::Training ? training : test, rule, config.evaluationTime, 1));
    return speeds;
  };
  std::optional<RuleEvolution> walked(RuleEvolution::create(dir.path() / "walked", config, false, 1, nullptr, walker));
  walked->run();
  using Set = RuleBodySet;
  const std::vector<std::pair<Set, size_t>> expected = {
      {Set::Training, 1}, {Set::Test, 1},  // the start rule
      {Set::Training, 5}, {Set::Test, 1},  // generation 1: its candidates at once, its best on the test body
      {Set::Training, 5}, {Set::Test, 1}};
  EXPECT_EQ(calls, expected);
  EXPECT_EQ(walked->best(), threads->best());
  EXPECT_EQ(walked->bestFitness(), threads->bestFitness());
  EXPECT_EQ(logWithoutTimes(dir.path() / "walked"), logWithoutTimes(dir.path() / "threads"));
  EXPECT_EQ(readAll(dir.path() / "walked" / "best.rule"), readAll(dir.path() / "threads" / "best.rule"));

  threads.reset();  // each holds its folder's lock
  walked.reset();

  // CMA-ES' state is the same too: one more generation, on threads for both, stays equal.
  auto more = config;
  more.generations = 3;
  for (const auto* name : {"threads", "walked"}) {
    auto resumed = RuleEvolution::resume(dir.path() / name, 2, more);
    resumed.run();
  }
  EXPECT_EQ(logWithoutTimes(dir.path() / "walked"), logWithoutTimes(dir.path() / "threads"));
  EXPECT_EQ(readAll(dir.path() / "walked" / "best.rule"), readAll(dir.path() / "threads" / "best.rule"));
}

TEST(RuleMpi, RanksTrainTheRuleThreadsTrainAndResumeAlike) {
  if (!hormodular::testing::onPath("mpirun"))
    SKIP_UNLESS_REQUIRED("mpirun is not installed (./run deps installs openmpi-bin)");
  TempDir dir;
  const auto at = [&](const char* name) { return quoted((dir.path() / name).string()); };
  const auto mpirun = [](int ranks) {
    return "env ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -x ASAN_OPTIONS -n " +
           std::to_string(ranks) + " " + quoted(HORMODULAR_BINARY) + " evolve-rule ";
  };
  CliResult r = runCli("evolve-rule --out " + at("threads") + kTinyRun + " --workers 2");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  r = runShell(mpirun(3) + "--out " + at("mpi") + kTinyRun + " --mpi");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("best rule:"), std::string::npos) << r.out;
  EXPECT_EQ(logWithoutTimes(dir.path() / "mpi"), logWithoutTimes(dir.path() / "threads"));
  EXPECT_EQ(readAll(dir.path() / "mpi" / "best.rule"), readAll(dir.path() / "threads" / "best.rule"));
  EXPECT_EQ(readAll(dir.path() / "mpi" / "bodies" / "train-02-5m.xml"),
            readAll(dir.path() / "threads" / "bodies" / "train-02-5m.xml"));

  // Resumed for one more generation, over two ranks and on threads: still the same run.
  r = runShell(mpirun(2) + "--resume " + at("mpi") + " --generations 3 --no-plot --mpi");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  r = runCli("evolve-rule --resume " + at("threads") + " --generations 3 --no-plot");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_EQ(logWithoutTimes(dir.path() / "mpi"), logWithoutTimes(dir.path() / "threads"));
  EXPECT_EQ(readAll(dir.path() / "mpi" / "best.rule"), readAll(dir.path() / "threads" / "best.rule"));

  // A bad option: rank 0 says so once, and nothing is written.
  r = runShell(mpirun(2) + "--out " + at("bad") + " --random-bodies 2:5:3:1 --mpi");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.out.find("error: --random-bodies: MIN 5 is above MAX 3"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("rank 1"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir.path() / "bad"));
}

}  // namespace
}  // namespace hormodular
