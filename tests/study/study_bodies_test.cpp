// SPDX-License-Identifier: GPL-3.0-or-later
// A study cell that is a body-evolution run (the study file's "bodies"): its runs are evolve-body
// runs, its batches the database's generations, the report compares it with the drawn robots.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "bodies/body_evolution.hpp"
#include "cli/cli_runner.hpp"
#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/topology/robot_description.hpp"
#include "required_tools.hpp"
#include "study/study_database.hpp"
#include "study/study_definition.hpp"
#include "study/study_files_testing.hpp"
#include "study/study_runner.hpp"
#include "study/study_testing.hpp"

namespace hormodular::study {
namespace {

namespace fs = std::filesystem;
using testing::readAll;
using testing::TempDir;
using testing::writeAll;

const std::string kRobots = std::string(HORMODULAR_SOURCE_DIR) + "/robots/";
const std::string kEvolveBinary = (fs::path(HORMODULAR_BINARY).parent_path() / "hormodular-evolve").string();

nlohmann::json tinyBodyCell() {
  return {{"name", "evolved"}, {"modules", "2:4"},   {"bodies", 4},           {"population", 2},
          {"batch", 2},        {"inner_budget", 10}, {"inner_population", 5}, {"eval_time", 1}};
}

// One drawn robot (the tripod, the cpg gait model: 5 candidates, 1 generation of 1 s) and one body
// cell of the same inner search (10 evaluations of 1 s), two seeds.
nlohmann::json mixedStudy() {
  return {{"name", "mixed"},
          {"robots", {kRobots + "multidof-7-tripod.xml"}},
          {"gait_models", {"cpg"}},
          {"seeds", {1, 2}},
          {"evolve", {{"population", 5}, {"generations", 1}, {"eval_time", 1}}},
          {"bodies", {tinyBodyCell()}}};
}

TEST(StudyBodies, ABodyCellIsAnEvolveBodyRunPerSeedComparedWithTheDrawnRobots) {
  TempDir dir("hormodular-study-bodies");
  const fs::path file = writeStudy(dir, mixedStudy());
  const fs::path out = dir.path() / "out";
  const auto run =
      testing::runShell(kEvolveBinary + " study " + file.string() + " -o " + out.string() + " --workers 2");
  ASSERT_EQ(run.exitCode, 0) << run.out;
  EXPECT_NE(run.out.find("study mixed: 4 of 4 runs done"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("bodies/evolved seed 2 body 4/4"), std::string::npos) << run.out;

  // Each seed's run folder is an evolve-body run of the cell's options and that seed, and the same
  // run, body for body, as evolve-body makes by hand.
  const StudyDefinition study = readStudyFile(file);
  ASSERT_EQ(study.cells.size(), 2u);
  ASSERT_TRUE(study.cells[1].bodies.has_value());
  for (const unsigned seed : {1u, 2u}) {
    const fs::path folder = out / "runs/bodies/evolved" / std::to_string(seed);
    EXPECT_TRUE(fs::is_regular_file(folder / "bodies.sqlite"));
    EXPECT_TRUE(fs::is_regular_file(folder / "bodies/B1.xml"));
    EXPECT_TRUE(fs::is_regular_file(folder / "bodies/B4.xml"));
    const auto runJson = nlohmann::json::parse(readAll(folder / "run.json"));
    EXPECT_EQ(runJson["seed"], seed);
    EXPECT_EQ(runJson["modules"], nlohmann::json({2, 4}));
    EXPECT_EQ(runJson["inner_budget"], 10);
  }
  const fs::path byHand = dir.path() / "by-hand";
  auto evolution = bodies::BodyEvolution::create(byHand, study.bodyConfigFor(study.cells[1], 2));
  evolution.run(1);
  const auto reference = bodies::BodyEvolution::resume(out / "runs/bodies/evolved/2").bodies();
  const auto handBodies = evolution.bodies();
  ASSERT_EQ(reference.size(), 4u);
  ASSERT_EQ(handBodies.size(), 4u);
  unsigned long innerEvaluations = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(reference[i].robotXml, handBodies[i].robotXml);
    EXPECT_EQ(reference[i].score, handBodies[i].score);
    innerEvaluations += reference[i].evaluations;
  }

  // The database: the cell (its robot its name, no robot file), the run's best body, its batches as
  // generations, the best body's gait as a genotype's rows.
  {
    Database db(out / kDatabaseFile, Database::Mode::ReadOnly);
    Statement cell = db.prepare("SELECT name, robot, robot_file, gait_model, terrain FROM cells WHERE id = 2");
    ASSERT_TRUE(cell.step());
    EXPECT_EQ(cell.text(0), "bodies/evolved");
    EXPECT_EQ(cell.text(1), "evolved");
    EXPECT_EQ(cell.text(2), "");
    EXPECT_EQ(cell.text(3), "cpg");
    EXPECT_EQ(cell.text(4), "flat");
    Statement row = db.prepare(
        "SELECT folder, status, generations_done, evaluations, best_cm_s FROM runs WHERE cell_id = 2 AND seed = 2");
    ASSERT_TRUE(row.step());
    EXPECT_EQ(row.text(0), "runs/bodies/evolved/2");
    EXPECT_EQ(row.text(1), "done");
    EXPECT_EQ(row.integer(2), 1);  // batches 0 (the first 2 bodies) and 1
    EXPECT_EQ(static_cast<unsigned long>(row.integer(3)), innerEvaluations);
    EXPECT_EQ(row.real(4), evolution.best()->score);
    Statement batches = db.prepare(
        "SELECT generation, generations.evaluations, generations.best_cm_s, median_cm_s, mean_cm_s, worst_cm_s FROM "
        "generations JOIN runs ON "
        "runs.id = generations.run_id WHERE runs.cell_id = 2 AND runs.seed = 2 ORDER BY generation");
    for (int batch = 0; batch < 2; ++batch) {
      ASSERT_TRUE(batches.step());
      EXPECT_EQ(batches.integer(0), batch);
      const auto& a = reference[static_cast<std::size_t>(2 * batch)];
      const auto& b = reference[static_cast<std::size_t>(2 * batch + 1)];
      ASSERT_TRUE(a.ok && b.ok);
      EXPECT_EQ(static_cast<unsigned long>(batches.integer(1)),
                batch == 0 ? a.evaluations + b.evaluations : innerEvaluations);
      EXPECT_EQ(batches.real(2), std::max(a.score, b.score));
      EXPECT_DOUBLE_EQ(batches.real(3), (a.score + b.score) / 2);
      EXPECT_DOUBLE_EQ(batches.real(4), (a.score + b.score) / 2);
      EXPECT_EQ(batches.real(5), std::min(a.score, b.score));
    }
    EXPECT_FALSE(batches.step());
    Statement best = db.prepare(
        "SELECT genotype FROM best_genotypes JOIN runs ON runs.id = best_genotypes.run_id WHERE runs.cell_id = 2 AND "
        "runs.seed = 2");
    ASSERT_TRUE(best.step());
    const std::string text = best.text(0);
    const auto champion = *evolution.best();
    EXPECT_NE(text.find("bodies/B" + std::to_string(champion.id) + ".xml"), std::string::npos) << text;
    std::size_t rows = 0;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);)
      if (!line.empty() && line[0] != '#') ++rows;
    EXPECT_EQ(rows, champion.gait["sets"].size() + 1);  // a row per key, then the frequency
  }

  // The report: both cells with their spread, and the U test between them.
  const auto json = testing::runShell(kEvolveBinary + " study report " + out.string() + " --json 2>/dev/null");
  ASSERT_EQ(json.exitCode, 0) << json.out;
  const auto report = nlohmann::json::parse(json.out);
  ASSERT_EQ(report["cells"].size(), 2u);
  EXPECT_EQ(report["cells"][0]["bodies"], false);
  EXPECT_EQ(report["cells"][1]["name"], "bodies/evolved");
  EXPECT_EQ(report["cells"][1]["bodies"], true);
  for (const auto& cell : report["cells"]) {
    EXPECT_EQ(cell["runs_done"], 2);
    EXPECT_TRUE(cell["median_cm_s"].is_number()) << cell.dump();
    EXPECT_TRUE(cell["q1_cm_s"].is_number()) << cell.dump();
  }
  const auto& seeds = report["cells"][1]["runs"];
  EXPECT_DOUBLE_EQ(report["cells"][1]["median_cm_s"].get<double>(),
                   (seeds[0]["best_cm_s"].get<double>() + seeds[1]["best_cm_s"].get<double>()) / 2);
  ASSERT_EQ(report["comparisons"].size(), 1u);
  EXPECT_EQ(report["comparisons"][0]["a"], "multidof-7-tripod/cpg/flat");
  EXPECT_EQ(report["comparisons"][0]["b"], "bodies/evolved");
  EXPECT_TRUE(report["comparisons"][0]["exact"].get<bool>());
  const auto text = testing::runShell(kEvolveBinary + " study report " + out.string());
  EXPECT_NE(text.out.find("multidof-7-tripod/cpg/flat vs bodies/evolved: U = "), std::string::npos) << text.out;
  if (hormodular::testing::toolForCheck("gnuplot", "the report's plots")) {
    const fs::path plots = dir.path() / "report";
    const auto drawn = testing::runShell(kEvolveBinary + " study report " + out.string() + " -o " + plots.string());
    ASSERT_EQ(drawn.exitCode, 0) << drawn.out;
    EXPECT_GT(fs::file_size(plots / "fitness-evolved.png"), 1000u);
    EXPECT_GT(fs::file_size(plots / "fitness-multidof-7-tripod.png"), 1000u);
    EXPECT_GT(fs::file_size(plots / "speeds.png"), 1000u);
  }
}

TEST(StudyBodies, BadBodyCellsAreRefusedNamingTheKeyBeforeAnythingIsWritten) {
  TempDir dir("hormodular-study-bodies");
  struct Case {
    std::function<void(nlohmann::json&)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](nlohmann::json& j) { j["bodies"] = "evolved"; }, "\"bodies\": must be a list"},
      {[](nlohmann::json& j) { j["bodies"] = {3}; }, "\"bodies[0]\": must be an object"},
      {[](nlohmann::json& j) { j["bodies"][0].erase("name"); }, "\"bodies[0].name\": missing"},
      {[](nlohmann::json& j) { j["bodies"][0]["name"] = "../up"; },
       "\"bodies[0].name\": \"../up\" is not a folder name"},
      {[](nlohmann::json& j) { j["bodies"][0]["name"] = ".."; }, "\"bodies[0].name\": \"..\" is not a folder name"},
      {[](nlohmann::json& j) { j["bodies"][0]["name"] = "multidof-7-tripod"; },
       "\"bodies[0].name\": \"multidof-7-tripod\" names the cells of robots[0]"},
      {[](nlohmann::json& j) { j["bodies"].push_back(j["bodies"][0]); },
       "\"bodies[1].name\": two body cells are named evolved"},
      {[](nlohmann::json& j) { j["bodies"][0]["colour"] = "red"; }, "\"bodies[0].colour\": unknown key"},
      {[](nlohmann::json& j) { j["bodies"][0]["modules"] = "5:3"; }, "\"bodies[0].modules\": \"5:3\""},
      {[](nlohmann::json& j) { j["bodies"][0]["modules"] = 4; }, "\"bodies[0].modules\": must be a string"},
      {[](nlohmann::json& j) { j["bodies"][0]["bodies"] = 0; }, "\"bodies[0].bodies\": 0 is out of range"},
      {[](nlohmann::json& j) { j["bodies"][0]["population"] = "ten"; }, "\"bodies[0].population\": must be"},
      {[](nlohmann::json& j) { j["bodies"][0]["crossover"] = 2; }, "\"bodies[0].crossover\": 2 is out of range"},
      {[](nlohmann::json& j) { j["bodies"][0]["inner_budget"] = 5; }, "\"bodies[0].inner_budget\": 5 evaluations"},
      {[](nlohmann::json& j) { j["bodies"][0]["inner_algorithm"] = "nope"; }, "\"bodies[0].inner_algorithm\""},
      {[](nlohmann::json& j) { j["bodies"][0]["algorithm"] = "nope"; }, "\"bodies[0].algorithm\": \"nope\""},
      {[](nlohmann::json& j) { j["bodies"][0]["gait_model"] = "nope"; }, "\"bodies[0].gait_model\": \"nope\""},
      {[](nlohmann::json& j) { j["bodies"][0]["inheritance"] = "darwin"; }, "\"bodies[0].inheritance\": \"darwin\""},
      {[](nlohmann::json& j) { j["bodies"][0]["descriptors"] = {"modules"}; }, "\"bodies[0].descriptors\": give two"},
      {[](nlohmann::json& j) { j["bodies"][0]["eval_time"] = -1; }, "\"bodies[0].eval_time\": -1 is out of range"},
      {[](nlohmann::json& j) {
         j["options"] = {{"physics", "round1"}};
       },
       "\"options.physics\": a study with body cells"},
      {[](nlohmann::json& j) {
         j["options"] = {{"protocol", "thesis"}};
       },
       "\"options.protocol\": a study with body"},
      {[](nlohmann::json& j) { j.erase("bodies"), j.erase("robots"); }, "\"robots\": missing"},
  };
  for (const auto& c : cases) {
    nlohmann::json j = mixedStudy();
    c.edit(j);
    const fs::path file = writeStudy(dir, j);
    const std::string message = errorOf(file);
    EXPECT_EQ(message.rfind(file.string() + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(c.message), std::string::npos) << "expected \"" << c.message << "\" in: " << message;
  }
  // Through the CLI: refused, and nothing written.
  nlohmann::json j = mixedStudy();
  j["bodies"][0]["inner_budget"] = 5;
  const fs::path out = dir.path() / "not-made";
  const auto refused =
      testing::runShell(kEvolveBinary + " study " + writeStudy(dir, j).string() + " -o " + out.string());
  EXPECT_EQ(refused.exitCode, 1) << refused.out;
  EXPECT_NE(refused.out.find("\"bodies[0].inner_budget\""), std::string::npos) << refused.out;
  EXPECT_FALSE(fs::exists(out));
}

TEST(StudyBodies, AStudyOfBodyCellsAloneNeedsNoRobotsAndGivesTheMixedStudysRuns) {
  TempDir dir("hormodular-study-bodies");
  nlohmann::json j = mixedStudy();
  j.erase("robots");
  j["seeds"] = {2};
  const StudyDefinition alone = readStudyFile(writeStudy(dir, j, "alone.json"));
  ASSERT_EQ(alone.cells.size(), 1u);
  EXPECT_EQ(alone.cells[0].name, "bodies/evolved");
  EXPECT_EQ(alone.runs().size(), 1u);
  j["robots"] = nlohmann::json::array();
  EXPECT_EQ(readStudyFile(writeStudy(dir, j, "empty.json")).cells.size(), 1u);
  // A body run is no MPI problem.
  EXPECT_THROW(alone.problemOfRun(0), Error);

  StudyRunOptions options;
  std::vector<StudyProgress> reports;
  options.progress = [&](const StudyProgress& p) { reports.push_back(p); };
  runStudy(alone, dir.path() / "alone", pagmo::bfe(ThreadEvaluator{1, nullptr}), options);
  ASSERT_FALSE(reports.empty());
  EXPECT_EQ(reports.back().bodiesDone, 4);
  EXPECT_EQ(reports.back().bodies, 4);
  EXPECT_TRUE(reports.back().runFinished);
  EXPECT_EQ(reports.back().cellsDone, 1u);
  // The same seed's run as in a study with robots: the cells do not disturb each other.
  const auto evolved = bodies::BodyEvolution::resume(dir.path() / "alone/runs/bodies/evolved/2").best();
  auto byHand = bodies::BodyEvolution::create(dir.path() / "by-hand", alone.bodyConfigFor(alone.cells[0], 2));
  byHand.run(2);
  ASSERT_TRUE(evolved && byHand.best());
  EXPECT_EQ(evolved->score, byHand.best()->score);
  EXPECT_EQ(evolved->robotXml, byHand.best()->robotXml);
}

// A body run goes to threads: under MPI the study is refused before anything is written.
TEST(StudyBodies, UnderMpiAStudyWithBodyCellsIsRefused) {
  if (!hormodular::testing::onPath("mpirun"))
    SKIP_UNLESS_REQUIRED("mpirun is not installed (./run deps installs openmpi-bin)");
  TempDir dir("hormodular-study-bodies");
  const fs::path file = writeStudy(dir, mixedStudy());
  const auto refused = testing::runShell(
      "env ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -x ASAN_OPTIONS -n 2 " +
      kEvolveBinary + " study " + file.string() + " -o " + (dir.path() / "none").string() + " --mpi");
  EXPECT_NE(refused.exitCode, 0);
  EXPECT_NE(refused.out.find("--mpi: a study with body cells"), std::string::npos) << refused.out;
  EXPECT_FALSE(fs::exists(dir.path() / "none"));
}

// studies/bodies-vs-drawn.json (not run here: over an hour) reads, and asks its question fairly:
// every body's inner search is the search each drawn robot gets.
TEST(StudyBodies, TheShippedBodiesAgainstDrawnStudyReadsWithTheSameInnerSearch) {
  const StudyDefinition study = readStudyFile(std::string(HORMODULAR_SOURCE_DIR) + "/studies/bodies-vs-drawn.json");
  ASSERT_EQ(study.cells.size(), 7u);
  EXPECT_EQ(study.runs().size(), 35u);
  ASSERT_EQ(study.bodyCells.size(), 1u);
  const StudyCell& cell = study.cells.back();
  ASSERT_TRUE(cell.bodies.has_value());
  const auto config = study.bodyConfigFor(cell, 1);
  EXPECT_EQ(config.limits.minModules, 4);
  EXPECT_EQ(config.limits.maxModules, 11);
  EXPECT_EQ(config.bodies, 600u);
  EXPECT_EQ(config.innerBudget, study.base.population * (study.base.generations + 1));
  EXPECT_EQ(config.innerPopulation, study.base.population);
  EXPECT_EQ(config.innerAlgorithm, study.base.algorithm);
  EXPECT_EQ(config.evaluationTime, study.base.evaluationTime);
  for (std::size_t c = 0; c + 1 < study.cells.size(); ++c) {
    EXPECT_EQ(study.cells[c].gaitModel, config.gaitModel);
    EXPECT_EQ(study.configFor(study.cells[c], 1).bounds.toString(), config.bounds.toString());
    EXPECT_LE(parseRobotXml(study.robots[study.cells[c].robot].xml, "robot", {}).robot->moduleCount(), 11);
  }
}

TEST(StudyBodies, AStudyKilledInItsBodyRunResumesToTheSameDatabase) {
  TempDir dir("hormodular-study-bodies");
  nlohmann::json j = mixedStudy();
  j.erase("robots");
  const fs::path file = writeStudy(dir, j);
  const std::string study = kEvolveBinary + " study " + file.string() + " --workers 1 -o ";
  const auto uninterrupted = testing::runShell(study + (dir.path() / "reference").string());
  ASSERT_EQ(uninterrupted.exitCode, 0) << uninterrupted.out;
  const std::string expected = testing::studyTablesOf(dir.path() / "reference" / kDatabaseFile);
  auto bodyFiles = [](const fs::path& folder) {
    std::set<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(folder / "runs"))
      if (e.path().extension() == ".xml" || e.path().filename() == "run.json")
        names.insert(fs::relative(e.path(), folder).string());
    return names;
  };
  // Steps (util/kill_point.hpp: every atomic file write and transaction, before and after) in the
  // study's start, in the first run's bodies and batches, in the second run's start and bodies (the
  // study has about 150).
  for (const int step : {3, 8, 15, 24, 33, 47, 60, 75, 90}) {
    const fs::path folder = dir.path() / ("killed-at-" + std::to_string(step));
    const auto killed =
        testing::runShell("HORMODULAR_TEST_KILL_AT=" + std::to_string(step) + " exec " + study + folder.string());
    ASSERT_TRUE(killed.exitCode == -1 || killed.exitCode == 128 + SIGKILL) << "step " << step << ": " << killed.out;
    const auto resumed = testing::runShell(study + folder.string() + " --resume");
    ASSERT_EQ(resumed.exitCode, 0) << "killed at step " << step << ", --resume: " << resumed.out;
    EXPECT_EQ(testing::studyTablesOf(folder / kDatabaseFile), expected) << "killed at step " << step;
    EXPECT_EQ(bodyFiles(folder), bodyFiles(dir.path() / "reference")) << "killed at step " << step;
    fs::remove_all(folder);
  }
}

}  // namespace
}  // namespace hormodular::study
