// SPDX-License-Identifier: GPL-3.0-or-later
// Body evolution end to end (docs/bodies.md): the CLI run, its folder and database, resuming after
// kill -9, the same bodies whatever the workers, MAP-Elites and the report, and bad input.
#include "bodies/body_evolution.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bodies/body_database.hpp"
#include "bodies/body_gait.hpp"
#include "cli/cli_runner.hpp"
#include "hormodular/error.hpp"
#include "hormodular/topology/body_variation.hpp"
#include "hormodular/topology/robot_writer.hpp"
#include "required_tools.hpp"

namespace hormodular::bodies {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::quoted;
using testing::runCli;
using testing::runShell;
using testing::TempDir;

// Small enough for a test: bodies of 2 to 4 modules, gait searches of 10 one-second runs.
const std::string kTinyRun =
    " --bodies 6 --population 3 --batch 3 --modules 2:4 --inner-budget 10 --inner-population 5 --eval-time 1 "
    "--seed 3 --no-plot";

BodyEvolutionConfig tinyConfig() {
  BodyEvolutionConfig c;
  c.bodies = 6;
  c.population = 3;
  c.batch = 3;
  c.limits.minModules = 2;
  c.limits.maxModules = 4;
  c.innerBudget = 10;
  c.innerPopulation = 5;
  c.evaluationTime = 1;
  c.seed = 3;
  return c;
}

// What a run found, without its timings: equal for two runs that evolved alike.
std::vector<std::string> results(const fs::path& folder) {
  std::vector<std::string> rows;
  BodyDatabase db(folder / kBodiesDatabase, BodyDatabase::Mode::ReadOnly);
  for (const BodyRecord& b : db.bodies())
    rows.push_back(std::to_string(b.id) + " " + std::to_string(b.batch) + " " + b.operation + " " +
                   std::to_string(b.parent.value_or(0)) + " " + std::to_string(b.otherParent.value_or(0)) + " " +
                   b.robotXml + " " + (b.ok ? "ok" : b.failure) + " " + std::to_string(b.score) + " " + b.gait.dump());
  return rows;
}

TEST(BodyEvolution, EveryBodyLandsAsARobotFileAndGaitFolderAndTheBestWalksAsReported) {
  TempDir dir;
  const fs::path out = dir.path() / "run";
  const CliResult r = runCli("evolve-body --out " + quoted(out.string()) + kTinyRun);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("best body:"), std::string::npos) << r.out;
  BodyDatabase db(out / kBodiesDatabase, BodyDatabase::Mode::ReadOnly);
  const auto bodies = db.bodies();
  ASSERT_EQ(bodies.size(), 6u);
  const BodyRecord* best = nullptr;
  for (const BodyRecord& b : bodies) {
    EXPECT_EQ(b.evaluations, 10u) << b.id;
    EXPECT_GE(b.modules, 2);
    EXPECT_LE(b.modules, 4);
    ASSERT_TRUE(fs::is_regular_file(bodyFile(out, b.id))) << b.id;
    const CliResult inspect = runCli("inspect " + quoted(bodyFile(out, b.id).string()));
    EXPECT_EQ(inspect.exitCode, 0) << inspect.out;
    ASSERT_TRUE(b.ok) << b.failure;
    EXPECT_TRUE(fs::is_directory(bodyGaitFolder(out, b.id)));
    if (!best || b.score > best->score) best = &b;
  }
  EXPECT_EQ(bodies[0].operation, "random");
  EXPECT_TRUE(bodies[4].parent.has_value());  // the second batch is bred from the first
  const CliResult walk = runCli("simulate " + quoted(bodyFile(out, best->id).string()) + " --gaits " +
                                quoted(bodyGaitFolder(out, best->id).string()) + " --gait-model cpg --time 1 --json");
  ASSERT_EQ(walk.exitCode, 0) << walk.out;
  const auto report = nlohmann::json::parse(walk.out.substr(walk.out.find('{')));
  EXPECT_NEAR(report.at("speed_cm_s").get<double>(), best->score, 1e-6) << walk.out;
  EXPECT_TRUE(fs::is_regular_file(out / "log.csv"));
  EXPECT_TRUE(fs::is_regular_file(out / "run.json"));
}

TEST(BodyEvolution, TheSameBodiesAndGaitsWhateverTheWorkers) {
  TempDir dir;
  for (unsigned workers : {1u, 2u}) {
    auto run = BodyEvolution::create(dir.path() / std::to_string(workers), tinyConfig());
    run.run(workers);
  }
  const auto one = results(dir.path() / "1");
  EXPECT_EQ(one.size(), 6u);
  EXPECT_EQ(one, results(dir.path() / "2"));
}

TEST(BodyEvolution, BodiesOverMpiRanksAreTheBodiesOfThreads) {
  if (!hormodular::testing::onPath("mpirun"))
    SKIP_UNLESS_REQUIRED("mpirun is not installed (./run deps installs openmpi-bin)");
  TempDir dir;
  auto threads = BodyEvolution::create(dir.path() / "threads", tinyConfig());
  threads.run(2);
  const std::string mpirun =
      "env ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -x ASAN_OPTIONS -n 3 " +
      quoted(HORMODULAR_BINARY) + " evolve-body ";
  const CliResult r = runShell(mpirun + "--out " + quoted((dir.path() / "mpi").string()) + kTinyRun + " --mpi");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_EQ(results(dir.path() / "mpi"), results(dir.path() / "threads"));
  // A bad option: rank 0 says so once, and nothing is written.
  const CliResult bad = runShell(mpirun + "--out " + quoted((dir.path() / "bad").string()) + " --modules 3:2 --mpi");
  EXPECT_NE(bad.exitCode, 0);
  EXPECT_NE(bad.out.find("error: --modules"), std::string::npos) << bad.out;
  EXPECT_EQ(bad.out.find("rank 1"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(dir.path() / "bad"));
}

TEST(BodyEvolution, ResumesAfterKill9ToTheSameResult) {
  TempDir dir;
  auto whole = BodyEvolution::create(dir.path() / "whole", tinyConfig());
  whole.run(2);
  // Killed at several places: making the database, writing a body's files, inside its transaction, in the second batch.
  for (int killAt : {3, 9, 14, 45, 70}) {
    const fs::path out = dir.path() / ("killed-" + std::to_string(killAt));
    const CliResult killed =
        runShell("HORMODULAR_TEST_KILL_AT=" + std::to_string(killAt) + " " + quoted(HORMODULAR_BINARY) +
                 " evolve-body --out " + quoted(out.string()) + kTinyRun + " --workers 2");
    ASSERT_NE(killed.exitCode, 0) << "kill point " << killAt << " was not reached: " << killed.out;
    const CliResult resumed = runCli("evolve-body --resume " + quoted(out.string()) + " --no-plot");
    ASSERT_EQ(resumed.exitCode, 0) << resumed.out;
    EXPECT_EQ(results(out), results(dir.path() / "whole")) << "kill point " << killAt;
  }
}

TEST(BodyEvolution, MapElitesKeepsTheBestOfEachCellAndTheReportShowsIt) {
  TempDir dir;
  BodyEvolutionConfig c = tinyConfig();
  c.algorithm = "map-elites";
  c.bodies = 9;
  auto run = BodyEvolution::create(dir.path() / "run", c);
  run.run(2);
  BodyDatabase db(dir.path() / "run" / kBodiesDatabase, BodyDatabase::Mode::ReadOnly);
  const auto bodies = db.bodies();
  const auto archive = db.archive();
  std::map<std::pair<int, int>, double> bestOfCell;
  for (const BodyRecord& b : bodies) {
    auto& cell = bestOfCell.try_emplace({b.modules, b.limbs}, -1e300).first->second;
    cell = std::max(cell, b.score);
  }
  ASSERT_EQ(archive.size(), bestOfCell.size());
  for (const auto& cell : archive) {
    const BodyRecord& elite = bodies.at(static_cast<size_t>(cell.body - 1));
    EXPECT_EQ(elite.modules, cell.x);
    EXPECT_EQ(elite.limbs, cell.y);
    EXPECT_EQ(elite.score, (bestOfCell[{cell.x, cell.y}]));
  }
  const fs::path reportDir = dir.path() / "report";
  // Standard output alone is the JSON; what it says on the side (a note) is kept apart and shown.
  const fs::path notes = dir.path() / "notes.txt";
  const CliResult report =
      runShell(quoted(HORMODULAR_BINARY) + " evolve-body report " + quoted((dir.path() / "run").string()) +
               " --json -o " + quoted(reportDir.string()) + " 2>" + quoted(notes.string()));
  ASSERT_EQ(report.exitCode, 0) << report.out << testing::readAll(notes);
  EXPECT_EQ(testing::readAll(notes), "");
  const auto json = nlohmann::json::parse(report.out);
  EXPECT_GT(json.at("elapsed_seconds").get<double>(), 0);  // the last batch's, over resumes
  EXPECT_EQ(json.at("archive").at("coverage").get<size_t>(), archive.size());
  EXPECT_EQ(json.at("best").size(), std::min<size_t>(6, bodies.size()));
  EXPECT_FALSE(json.at("lineage").empty());
  for (const char* file : {"report.txt", "report.json", "map.png", "best-bodies.png"})
    EXPECT_TRUE(fs::is_regular_file(reportDir / file)) << file;
  // Again into the same folder (an earlier report): replaced; into a folder of someone else's: refused.
  EXPECT_EQ(runCli("evolve-body report " + quoted((dir.path() / "run").string()) + " -o " + quoted(reportDir.string()))
                .exitCode,
            0);
  fs::create_directories(dir.path() / "mine");
  testing::writeAll(dir.path() / "mine" / "notes.txt", "mine");
  const CliResult refused = runCli("evolve-body report " + quoted((dir.path() / "run").string()) + " -o " +
                                   quoted((dir.path() / "mine").string()));
  EXPECT_NE(refused.exitCode, 0);
  EXPECT_NE(refused.out.find("holds files hormodular did not write"), std::string::npos) << refused.out;
  EXPECT_EQ(testing::readAll(dir.path() / "mine" / "notes.txt"), "mine");
  EXPECT_FALSE(fs::exists(dir.path() / "mine" / "report.txt"));
  const CliResult text = runCli("evolve-body report " + quoted((dir.path() / "run").string()));
  EXPECT_NE(text.out.find("Best bodies:"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("Lineage of the best body"), std::string::npos) << text.out;
}

TEST(BodyEvolution, LamarckianChildrenStartFromTheirParentsGait) {
  TempDir dir;
  BodyEvolutionConfig c = tinyConfig();
  c.lamarckian = true;
  auto lamarckian = BodyEvolution::create(dir.path() / "lamarckian", c);
  lamarckian.run(2);
  auto plain = BodyEvolution::create(dir.path() / "none", tinyConfig());
  plain.run(2);
  // The first batch has no parents: the same. Children differ (their first individual is inherited).
  const auto a = results(dir.path() / "lamarckian"), b = results(dir.path() / "none");
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(a[i], b[i]);
  EXPECT_NE(a, b);
}

TEST(BodyEvolution, ABodyThatCannotBeBuiltIsAFailureWithItsReasonNotAnError) {
  const nlohmann::json task = bodyTask(tinyConfig(), "<ModularRobot name=\"broken\"><Module>", "B9", 1, nullptr);
  const nlohmann::json result = evaluateBodyTask(task);
  EXPECT_FALSE(result.at("ok").get<bool>());
  EXPECT_NE(result.at("failure").get<std::string>(), "");
  EXPECT_TRUE(result.at("score").is_null());
  // A body that can: its score is its best gait's, and the same task gives the same result.
  const auto body = randomBody(5, tinyConfig().limits, tinyConfig().settings.module, "B1");
  const nlohmann::json good = bodyTask(tinyConfig(), robotXml(*body), "B1", 7, nullptr);
  const nlohmann::json first = evaluateBodyTask(good);
  ASSERT_TRUE(first.at("ok").get<bool>()) << first.dump();
  EXPECT_EQ(first.at("evaluations").get<int>(), 10);
  auto withoutTimes = [](nlohmann::json r) {
    r.erase("seconds");
    r.erase("build_seconds");
    return r;
  };
  EXPECT_EQ(withoutTimes(evaluateBodyTask(good)), withoutTimes(first));
}

class BadBodyEvolution : public ::testing::TestWithParam<std::pair<std::string, std::string>> {};

TEST_P(BadBodyEvolution, IsRefusedNamingTheOptionAndWritesNothing) {
  TempDir dir;
  const fs::path out = dir.path() / "run";
  const auto& [arguments, expected] = GetParam();
  // The tiny run's options, but the one under test.
  std::string command = "evolve-body --out " + quoted(out.string()) + " " + arguments;
  std::istringstream tiny(kTinyRun);
  for (std::string flag, value; tiny >> flag;) {
    value.clear();
    if (flag != "--no-plot") tiny >> value;
    if (arguments.find(flag + " ") == std::string::npos) command += " " + flag + " " + value;
  }
  const CliResult r = runCli(command);
  EXPECT_NE(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find(expected), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out)) << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    Options, BadBodyEvolution,
    ::testing::Values(
        std::pair{"--modules 3:2", "--modules"}, std::pair{"--modules 0:3", "--modules"},
        std::pair{"--modules 1:251", "--modules"}, std::pair{"--modules nan", "--modules"},
        std::pair{"--inner-budget 0", "--inner-budget"}, std::pair{"--inner-budget 9", "--inner-budget"},
        std::pair{"--descriptors modules,wings", "wings"}, std::pair{"--descriptors modules", "--descriptors"},
        std::pair{"--inner-algorithm nope", "--inner-algorithm"}, std::pair{"--algorithm nope", "--algorithm"},
        std::pair{"--bodies 0", "--bodies"}, std::pair{"--bodies -1", "--bodies"},
        std::pair{"--bodies 1e300", "--bodies"}, std::pair{"--eval-time nan", "--eval-time"},
        std::pair{"--eval-time inf", "--eval-time"}, std::pair{"--eval-time 0", "--eval-time"},
        std::pair{"--crossover 2", "--crossover"}, std::pair{"--inheritance darwinian", "--inheritance"},
        std::pair{"--from /nonexistent.xml", "/nonexistent.xml"},
        std::pair{"--from " HORMODULAR_SOURCE_DIR "/robots/multidof-7-tripod.xml", "multidof-7-tripod"},
        std::pair{"--gait-model nope", "--gait-model"}, std::pair{"--population 0", "--population"},
        std::pair{"--batch 0", "--batch"}, std::pair{"--batch nan", "--batch"},
        std::pair{"--crossover nan", "--crossover"}, std::pair{"--crossover -1", "--crossover"},
        std::pair{"--max-depth 0", "--max-depth"}, std::pair{"--max-depth 1e300", "--max-depth"},
        std::pair{"--seed -1", "--seed"}, std::pair{"--seed 1e300", "--seed"}, std::pair{"--workers 0", "--workers"},
        std::pair{"--workers inf", "--workers"}, std::pair{"--inner-population 0", "--inner-population"},
        std::pair{"--inner-population 2", "--inner-population"}, std::pair{"--modules ''", "--modules"},
        std::pair{"--bodies ''", "--bodies"}, std::pair{"--bodies 3 --bodies 4", "--bodies"},
        std::pair{"--eval-time 1e300", "--eval-time"}, std::pair{"--descriptors ''", "--descriptors"},
        std::pair{"--modules 12 --max-depth 1", "--modules"},
        std::pair{"--descriptors modules,limbs,", "--descriptors"}, std::pair{"--fitness walk", "--fitness"},
        std::pair{"--fitness direction:nan", "--fitness: the heading nan"},
        std::pair{"--fitness cost-of-transport", "--fitness: cost-of-transport is lower-is-better"},
        std::pair{"--fitness ''", "--fitness"}));

TEST(BodyEvolution, AFitnessScoresEveryBodyAndTheBestWalksToItsScore) {
  TempDir dir;
  const fs::path out = dir.path() / "run";
  const CliResult r = runCli("evolve-body --out " + quoted(out.string()) + kTinyRun + " --fitness direction:90");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("(direction:90)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--fitness direction:90"), std::string::npos) << r.out;
  EXPECT_EQ(
      BodyEvolutionConfig::fromJson(nlohmann::json::parse(testing::readAll(out / "run.json")), "run.json").fitness,
      parseFitness("direction:90"));
  BodyDatabase db(out / kBodiesDatabase, BodyDatabase::Mode::ReadOnly);
  const auto bodies = db.bodies();
  const auto best = std::max_element(bodies.begin(), bodies.end(),
                                     [](const BodyRecord& a, const BodyRecord& b) { return a.score < b.score; });
  const CliResult walk = runCli("simulate " + quoted(bodyFile(out, best->id).string()) + " --gaits " +
                                quoted(bodyGaitFolder(out, best->id).string()) +
                                " --gait-model cpg --time 1 --fitness direction:90 --json");
  ASSERT_EQ(walk.exitCode, 0) << walk.out;
  const auto report = nlohmann::json::parse(walk.out.substr(walk.out.find('{')));
  EXPECT_NEAR(report.at("fitness").at("score").get<double>(), best->score, 1e-6) << walk.out;
  // Along +y, not the straight-line speed: the two differ for a body that walks any other way.
  EXPECT_LE(report.at("fitness").at("score").get<double>(), report.at("speed_cm_s").get<double>() + 1e-9);
  // A speed run's run.json is as it was before fitness measures: no key.
  EXPECT_FALSE(tinyConfig().toJson().contains("fitness"));
}

TEST(BodyEvolution, AFolderHoldingOtherFilesIsRefusedAndKept) {
  TempDir dir;
  testing::writeAll(dir.path() / "notes.txt", "mine");
  const CliResult r = runCli("evolve-body --out " + quoted(dir.path().string()) + kTinyRun);
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.out.find("notes.txt"), std::string::npos) << r.out;
  EXPECT_EQ(testing::readAll(dir.path() / "notes.txt"), "mine");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator{}), 1);
}

TEST(BodyEvolution, ResumeKeepsTheOptionsItStartedWith) {
  TempDir dir;
  const fs::path out = dir.path() / "run";
  ASSERT_EQ(runCli("evolve-body --out " + quoted(out.string()) + kTinyRun).exitCode, 0);
  const auto before = results(out);
  const CliResult r = runCli("evolve-body --resume " + quoted(out.string()) + " --bodies 9");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.out.find("--bodies"), std::string::npos) << r.out;
  EXPECT_EQ(results(out), before);
  const CliResult none = runCli("evolve-body --resume " + quoted((dir.path() / "nothing").string()));
  EXPECT_NE(none.exitCode, 0);
  const CliResult both = runCli("evolve-body --resume " + quoted(out.string()) + " --out " + quoted(out.string()));
  EXPECT_NE(both.exitCode, 0);
}

}  // namespace
}  // namespace hormodular::bodies
