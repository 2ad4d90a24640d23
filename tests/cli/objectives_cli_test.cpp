// SPDX-License-Identifier: GPL-3.0-or-later
// `evolve --objectives` from the command line (docs/tasks.md): a front that simulate reproduces,
// resumed after kill -9 bit for bit, the same over MPI ranks, and its bad input refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli/cli_runner.hpp"
#include "required_tools.hpp"

namespace {

namespace fs = std::filesystem;
using hormodular::testing::CliResult;
using hormodular::testing::quoted;
using hormodular::testing::readAll;
using hormodular::testing::runCli;
using hormodular::testing::TempDir;

const std::string kTripod = std::string(HORMODULAR_SOURCE_DIR) + "/robots/multidof-7-tripod.xml";
const std::string kFrontRun =
    " --objectives speed,cost-of-transport --population 8 --generations 3 --eval-time 2 "
    "--seed 7 --workers 1 --no-video";

// front.csv's member k: {speed, cost of transport}.
std::pair<double, double> member(const fs::path& run, int k) {
  std::istringstream csv(readAll(run / "front.csv"));
  std::string line;
  for (int i = 0; i <= k && std::getline(csv, line);) ++i;
  std::istringstream fields(line);
  std::string number, speed, cost;
  std::getline(fields, number, ',');
  std::getline(fields, speed, ',');
  std::getline(fields, cost, ',');
  EXPECT_EQ(number, std::to_string(k)) << line;
  return {std::stod(speed), std::stod(cost)};
}

nlohmann::json jsonOf(const CliResult& r) {
  return nlohmann::json::parse(r.out.substr(r.out.find('{')));
}

// log.csv without its elapsed_s column (the seventh).
std::string logWithoutTimes(const fs::path& run) {
  std::istringstream in(readAll(run / "log.csv"));
  std::string out;
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    int column = 0;
    for (std::string field; std::getline(fields, field, ',');)
      if (column++ != 6) out += field + ",";
    out += "\n";
  }
  return out;
}

TEST(ObjectivesCli, EveryMemberOfTheFrontWalksToItsScoresInSimulate) {
  TempDir dir;
  const fs::path open = dir.path() / "open", cpg = dir.path() / "cpg";
  const CliResult r = runCli("evolve " + kTripod + " --out " + quoted(open.string()) + kFrontRun);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("Pareto front of speed,cost-of-transport: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("front.csv front/"), std::string::npos) << r.out;
  // Sinusoid runs are evaluated open loop: --open-loop --params walks a member as it was scored.
  const auto [speed, cost] = member(open, 1);
  const CliResult walk =
      runCli("simulate " + kTripod + " --open-loop --params " + quoted((open / "front/1/gait.genotype").string()) +
             " --time 2 --fitness cost-of-transport --json");
  ASSERT_EQ(walk.exitCode, 0) << walk.out;
  EXPECT_NEAR(jsonOf(walk)["speed_cm_s"].get<double>(), speed, 1e-9 * speed);
  EXPECT_NEAR(jsonOf(walk)["fitness"]["score"].get<double>(), cost, 1e-9 * cost);
  // cpg runs are evaluated through the hormone controller: --gaits walks a member as it was scored.
  const CliResult c = runCli("evolve " + kTripod + " --out " + quoted(cpg.string()) + kFrontRun + " --gait-model cpg");
  ASSERT_EQ(c.exitCode, 0) << c.out;
  const auto last = nlohmann::json::parse(readAll(cpg / "summary.json"))["front_size"].get<int>();
  for (int k = 1; k <= last; ++k) {
    const auto [s, t] = member(cpg, k);
    const CliResult m =
        runCli("simulate " + kTripod + " --gaits " + quoted((cpg / "front" / std::to_string(k)).string()) +
               " --gait-model cpg --time 2 --json");
    ASSERT_EQ(m.exitCode, 0) << m.out;
    EXPECT_NEAR(jsonOf(m)["speed_cm_s"].get<double>(), s, 1e-6) << k;
    EXPECT_NEAR(jsonOf(m)["cost_of_transport"].get<double>(), t, 1e-6 * t) << k;
  }
}

TEST(ObjectivesCli, AKilledRunResumesToTheSameFrontAndRefusesChangedObjectives) {
  TempDir dir;
  const fs::path whole = dir.path() / "whole", killed = dir.path() / "killed";
  const std::string longer =
      " --objectives speed,cost-of-transport --population 8 --generations 6 --eval-time 3 "
      "--seed 7 --workers 1 --no-video";
  ASSERT_EQ(runCli("evolve " + kTripod + " --out " + quoted(whole.string()) + longer).exitCode, 0);
  ASSERT_TRUE(hormodular::testing::killWhen(
      HORMODULAR_BINARY,
      {"evolve", kTripod, "--out", killed.string(), "--objectives", "speed,cost-of-transport", "--population", "8",
       "--generations", "6", "--eval-time", "3", "--seed", "7", "--workers", "1", "--no-video"},
      [&] { return fs::exists(killed / "log.csv") && readAll(killed / "log.csv").find("\n2,") != std::string::npos; }))
      << "the run finished before it could be killed";
  const CliResult resumed = runCli("evolve --resume " + quoted(killed.string()) + " --workers 2 --no-video");
  ASSERT_EQ(resumed.exitCode, 0) << resumed.out;
  EXPECT_EQ(readAll(killed / "front.csv"), readAll(whole / "front.csv"));
  EXPECT_EQ(logWithoutTimes(killed), logWithoutTimes(whole));
  EXPECT_EQ(readAll(killed / "front/1/gait.genotype"), readAll(whole / "front/1/gait.genotype"));
  for (const std::string flag : {"--objectives speed,turn", "--fitness turn", "--algorithm moead"}) {
    const CliResult refused = runCli("evolve --resume " + quoted(killed.string()) + " " + flag);
    EXPECT_EQ(refused.exitCode, 1) << flag << ": " << refused.out;
    EXPECT_NE(refused.out.find("keeps what it was started with"), std::string::npos) << refused.out;
  }
}

TEST(ObjectivesCli, AFileOfSomeoneElseInTheFrontIsNeverRemoved) {
  TempDir dir;
  const fs::path out = dir.path() / "run";
  const std::string start = "evolve " + kTripod + " --out " + quoted(out.string()) + kFrontRun;
  ASSERT_EQ(runCli(start).exitCode, 0);
  hormodular::testing::writeAll(out / "front/1/notes.md", "mine");
  const CliResult forced = runCli(start + " --force");
  EXPECT_EQ(forced.exitCode, 1) << forced.out;
  EXPECT_NE(forced.out.find("notes.md: is not a file the run's front holds"), std::string::npos) << forced.out;
  EXPECT_EQ(readAll(out / "front/1/notes.md"), "mine");
  fs::remove(out / "front/1/notes.md");
  EXPECT_EQ(runCli(start + " --force").exitCode, 0);  // the run's own front is started over
  EXPECT_TRUE(fs::is_regular_file(out / "front/1/gait.genotype"));
}

TEST(ObjectivesCli, MpiRanksGiveTheFrontOfThreads) {
  if (!hormodular::testing::onPath("mpirun"))
    SKIP_UNLESS_REQUIRED("mpirun is not installed (./run deps installs openmpi-bin)");
  TempDir dir;
  const fs::path threads = dir.path() / "threads", ranks = dir.path() / "ranks";
  ASSERT_EQ(runCli("evolve " + kTripod + " --out " + quoted(threads.string()) + kFrontRun).exitCode, 0);
  const CliResult r = hormodular::testing::runShell(
      "env ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -x ASAN_OPTIONS -n 3 " +
      quoted(HORMODULAR_BINARY) + " evolve " + kTripod + " --out " + quoted(ranks.string()) + " --mpi" +
      kFrontRun.substr(0, kFrontRun.find(" --workers")) + " --no-video");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_EQ(readAll(ranks / "front.csv"), readAll(threads / "front.csv"));
}

TEST(ObjectivesCli, BadObjectivesAreRefusedAndWriteNothing) {
  TempDir dir;
  const fs::path out = dir.path() / "run";
  const std::pair<std::string, std::string> cases[] = {
      {"--objectives speed", "error: --objectives: one objective is a --fitness"},
      {"--objectives speed,speed", "error: --objectives: speed is given twice"},
      {"--objectives speed,walk", "error: --objectives: \"walk\" is not a fitness measure"},
      {"--objectives speed,direction:nan", "error: --objectives: the heading nan is not a finite number"},
      {"--objectives ''", "error: --objectives: the value is empty"},
      {"--objectives speed, --population 8", "error: --objectives: an empty fitness"},
      {"--objectives speed,cost-of-transport --fitness turn", "error: --objectives and --fitness: give one"},
      {"--objectives speed,cost-of-transport --algorithm de", "error: de optimises one objective"},
      {"--algorithm nsga2 --population 8", "error: nsga2 is an algorithm of several objectives"},
      {"--objectives speed,cost-of-transport --population 10",
       "error: a population of 10: nsga2 needs a population that is a multiple of 4"},
      {"--objectives speed,turn --objectives speed,target:1:1", "error: --objectives: given 2 times"},
  };
  for (const auto& [args, message] : cases) {
    const CliResult r = runCli("evolve " + kTripod + " --out " + quoted(out.string()) + " " + args + " --no-video");
    EXPECT_EQ(r.exitCode, 1) << args << ": " << r.out;
    EXPECT_EQ(r.out.rfind(message, 0), 0u) << args << ": " << r.out;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

}  // namespace
