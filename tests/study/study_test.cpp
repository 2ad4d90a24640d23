// SPDX-License-Identifier: GPL-3.0-or-later
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "hormodular/evolve/evaluators.hpp"
#include "required_tools.hpp"
#include "sqlite/sqlite.hpp"
#include "study/study_database.hpp"
#include "study/study_definition.hpp"
#include "study/study_files_testing.hpp"
#include "study/study_report.hpp"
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

// A small study: the tripod, two gait models, two seeds, 5 candidates, 2 generations of 1 s.
nlohmann::json smallStudy() {
  return {{"name", "small"},
          {"robots", {kRobots + "multidof-7-tripod.xml"}},
          {"gait_models", {"sinusoid", "cpg"}},
          {"seeds", {3, 4}},
          {"evolve", {{"population", 5}, {"generations", 2}, {"eval_time", 1}}}};
}

TEST(StudyFile, EveryMistakeNamesTheFileAndTheKey) {
  TempDir dir("hormodular-study");
  struct Case {
    std::function<void(nlohmann::json&)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](nlohmann::json& j) { j["populaton"] = 3; }, "\"populaton\": unknown key"},
      {[](nlohmann::json& j) { j["evolve"]["generatons"] = 3; }, "\"evolve.generatons\": unknown key"},
      {[](nlohmann::json& j) { j.erase("seeds"); }, "\"seeds\": missing"},
      {[](nlohmann::json& j) { j["seeds"] = nlohmann::json::array(); }, "\"seeds\": must be a non-empty list"},
      {[](nlohmann::json& j) {
         j["seeds"] = {1, 2, 1};
       },
       "\"seeds\": seed 1 is listed twice"},
      {[](nlohmann::json& j) {
         j["seeds"] = {1, -1};
       },
       "\"seeds[1]\": -1 is out of range"},
      {[](nlohmann::json& j) { j["seeds"] = {1.5}; }, "\"seeds[0]\""},
      {[](nlohmann::json& j) {
         j["gait_models"] = {"sinusoid", "cgp"};
       },
       "\"gait_models\": \"cgp\" is not a gait model"},
      {[](nlohmann::json& j) { j["terrains"] = {"rocky"}; }, "\"terrains[0]\""},
      {[](nlohmann::json& j) {
         j["terrains"] = {"flat", "slope:5", "slope=5"};
       },
       "\"terrains\": two terrains make the same cell name multidof-7-tripod/sinusoid/slope-5 (\"slope:5\" and "
       "\"slope=5\")"},
      {[](nlohmann::json& j) { j["terrains"] = {"slope:95"}; }, "\"terrains[0]\""},
      {[](nlohmann::json& j) { j["robots"] = {"no-such-robot.xml"}; }, "\"robots[0]\": "},
      {[](nlohmann::json& j) {
         j["robots"] = {kRobots + "multidof-7-tripod.xml", kRobots + "../robots/multidof-7-tripod.xml"};
       },
       "\"robots[1]\": two robots are named multidof-7-tripod"},
      {[](nlohmann::json& j) { j["evolve"]["population"] = 0; }, "\"evolve.population\""},
      {[](nlohmann::json& j) { j["evolve"]["eval_time"] = 1e300; }, "\"evolve.eval_time\""},
      {[](nlohmann::json& j) { j["evolve"]["algorithm"] = "magic"; }, "magic"},
      {[](nlohmann::json& j) { j["options"]["protocol"] = "gossip"; },
       "\"options.protocol\": \"gossip\" is not a protocol"},
      {[](nlohmann::json& j) { j["options"]["physics"] = "moon"; }, "\"options.physics\""},
      {[](nlohmann::json& j) { j.erase("name"); }, "\"name\": missing"},
      {[](nlohmann::json& j) { j["evolve"]["fitness"] = "walk"; }, "\"evolve.fitness\": \"walk\" is not a fitness"},
      {[](nlohmann::json& j) { j["evolve"]["fitness"] = "direction:nan"; }, "\"evolve.fitness\": the heading nan"},
      {[](nlohmann::json& j) { j["evolve"]["fitness"] = 3; }, "\"evolve.fitness\": must be a non-empty string"},
      {[](nlohmann::json& j) { j["evolve"]["fitness"] = "cost-of-transport"; },
       "\"evolve.fitness\": cost-of-transport is lower-is-better"},
  };
  for (const auto& c : cases) {
    nlohmann::json j = smallStudy();
    c.edit(j);
    const fs::path file = writeStudy(dir, j);
    const std::string error = errorOf(file);
    EXPECT_EQ(error.rfind(file.string(), 0), 0u) << error;
    EXPECT_NE(error.find(c.message), std::string::npos) << j.dump() << "\n" << error;
  }
  writeAll(dir.path() / "broken.json", "{\"name\": \"x\",\n \"seeds\": [1,}");
  EXPECT_NE(errorOf(dir.path() / "broken.json").find("broken.json:2"), std::string::npos)
      << errorOf(dir.path() / "broken.json");
}

TEST(StudyFile, AFitnessReachesEveryRunAndTheFingerprintOnlyWhenItIsNotSpeed) {
  TempDir dir("hormodular-study");
  nlohmann::json j = smallStudy();
  const StudyDefinition plain = readStudyFile(writeStudy(dir, j));
  EXPECT_EQ(plain.configFor(plain.cells.at(0), 3).evaluation.fitness, Fitness{});
  EXPECT_EQ(plain.fingerprint().find("fitness"), std::string::npos);  // round 3's fingerprints stay
  j["evolve"]["fitness"] = "target:1:2";
  const StudyDefinition aimed = readStudyFile(writeStudy(dir, j, "aimed.json"));
  for (const auto& cell : aimed.cells)
    EXPECT_EQ(aimed.configFor(cell, 4).evaluation.fitness, parseFitness("target:1:2")) << cell.name;
  EXPECT_NE(aimed.fingerprint().find("\"fitness\": \"target:1:2\""), std::string::npos) << aimed.fingerprint();
  EXPECT_EQ(aimed.problemOfRun(0).evaluation().fitness, parseFitness("target:1:2"));
}

TEST(StudyFile, CellsArePathsRelativeToTheStudyFileAndNamedForTheirFolders) {
  TempDir dir("hormodular-study");
  fs::create_directories(dir.path() / "sub");
  fs::copy_file(kRobots + "multidof-7-tripod.xml", dir.path() / "tripod.xml");
  nlohmann::json j = smallStudy();
  j["robots"] = {"../tripod.xml", {{"file", kRobots + "multidof-9-quad.xml"}, {"bounds", "A=0:40"}}};
  j["terrains"] = {"flat", "rough:0.01:0.5"};
  const StudyDefinition d = readStudyFile(writeStudy(dir, j, "sub/s.json"));
  ASSERT_EQ(d.cells.size(), 8u);
  EXPECT_EQ(d.cells[0].name, "tripod/sinusoid/flat");
  EXPECT_EQ(d.cells[1].name, "tripod/sinusoid/rough-0.01-0.5");
  EXPECT_EQ(d.cells[7].name, "multidof-9-quad/cpg/rough-0.01-0.5");
  EXPECT_EQ(d.configFor(d.cells[4], 4).bounds.toString(), GenotypeBounds::parse("A=0:40").toString());
  EXPECT_TRUE(d.configFor(d.cells[0], 3).evaluation.terrains.empty());  // flat: as evolve without --terrain
  EXPECT_EQ(d.configFor(d.cells[1], 3).evaluation.terrains.size(), 1u);
  EXPECT_EQ(d.configFor(d.cells[1], 3).seed, 3u);
}

std::string runError(const std::function<void()>& work) {
  try {
    work();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(StudyFile, ARobotStemOfDotsOrOtherCharactersNamesAFolderInsideRunsAndTwoThatMeetAreRefused) {
  TempDir dir("hormodular-study");
  // "...xml" has the stem "..", "..xml" the stem ".", "a b.xml" a space.
  for (const char* name : {"...xml", "..xml", "a b.xml", ".hidden.xml", "a-b.xml"})
    fs::copy_file(kRobots + "multidof-7-tripod.xml", dir.path() / name);
  nlohmann::json j = smallStudy();
  j["gait_models"] = {"sinusoid"};
  j["robots"] = {"...xml", "..xml", "a b.xml", ".hidden.xml"};
  const StudyDefinition d = readStudyFile(writeStudy(dir, j));
  ASSERT_EQ(d.cells.size(), 4u);
  EXPECT_EQ(d.cells[0].name, "--/sinusoid/flat");
  EXPECT_EQ(d.cells[1].name, "-/sinusoid/flat");
  EXPECT_EQ(d.cells[2].name, "a-b/sinusoid/flat");
  EXPECT_EQ(d.cells[3].name, "-hidden/sinusoid/flat");
  j["robots"] = {"a b.xml", "a-b.xml"};
  const std::string error = errorOf(writeStudy(dir, j));
  EXPECT_NE(error.find("\"robots[1]\": two robots are named a-b (a b.xml and a-b.xml)"), std::string::npos) << error;

  // The run of "...xml" goes under runs/, and nothing of the study outside its folder.
  j["robots"] = {"...xml"};
  j["seeds"] = {3};
  j["evolve"] = {{"population", 5}, {"generations", 1}, {"eval_time", 0.2}};
  const fs::path study = dir.path() / "in" / "study";
  fs::create_directories(dir.path() / "in");
  runStudy(readStudyFile(writeStudy(dir, j)), study, pagmo::bfe(ThreadEvaluator{1, nullptr}), StudyRunOptions{});
  EXPECT_TRUE(fs::is_regular_file(study / "runs/--/sinusoid/flat/3/checkpoint.bin"));
  std::set<std::string> top, besideTheStudy;
  for (const auto& e : fs::directory_iterator(study)) top.insert(e.path().filename().string());
  EXPECT_EQ(top, (std::set<std::string>{".hormodular.lock", "runs", "study.json", "study.sqlite"}));
  for (const auto& e : fs::directory_iterator(dir.path() / "in")) besideTheStudy.insert(e.path().filename().string());
  EXPECT_EQ(besideTheStudy, std::set<std::string>{"study"});
}

TEST(StudyFile, AbsurdCountsAreRefusedNamingTheKeyBeforeAnyFileIsRead) {
  TempDir dir("hormodular-study");
  nlohmann::json j = smallStudy();
  j["seeds"] = nlohmann::json::array();
  for (unsigned s = 0; s < 1000000; ++s) j["seeds"].push_back(s);
  j["robots"] = {"not-read-yet.xml"};
  std::string error = errorOf(writeStudy(dir, j));
  EXPECT_NE(error.find("\"seeds\": 1000000 seeds is more than a study runs (at most 10000)"), std::string::npos)
      << error;
  // At the bound the seeds are checked in O(n log n), and another key's mistake comes before any
  // robot file is read.
  j["seeds"] = nlohmann::json::array();
  for (unsigned s = 0; s < kMaxSeeds; ++s) j["seeds"].push_back(s);
  j["gait_models"] = {"cgp"};
  error = errorOf(writeStudy(dir, j));
  EXPECT_NE(error.find("\"gait_models\": \"cgp\" is not a gait model"), std::string::npos) << error;
  j["gait_models"] = {"sinusoid"};
  j["seeds"][kMaxSeeds - 1] = 17;
  error = errorOf(writeStudy(dir, j));
  EXPECT_NE(error.find("\"seeds\": seed 17 is listed twice"), std::string::npos) << error;
  j["seeds"][kMaxSeeds - 1] = kMaxSeeds - 1;
  error = errorOf(writeStudy(dir, j));
  EXPECT_NE(error.find("\"robots[0]\": "), std::string::npos) << error;  // only now the robot is read
  // The product: 11 terrains x 10000 seeds.
  j["terrains"] = nlohmann::json::array();
  for (int t = 1; t <= 11; ++t) j["terrains"].push_back("slope:" + std::to_string(t));
  error = errorOf(writeStudy(dir, j));
  EXPECT_NE(error.find("\"seeds\": 1 robots x 1 gait models x 11 terrains x 10000 seeds make 110000 runs, more than "
                       "a study runs (at most 100000)"),
            std::string::npos)
      << error;
  j["terrains"] = nlohmann::json::array();
  for (std::size_t t = 0; t <= kMaxTerrains; ++t) j["terrains"].push_back("slope:" + std::to_string(t));
  error = errorOf(writeStudy(dir, j));
  EXPECT_NE(error.find("\"terrains\": 1001 terrains is more than a study runs (at most 1000)"), std::string::npos)
      << error;
}

// A FIFO would block the reader for ever and /dev/zero never end: refused before anything is read,
// as the study file, a robot file, the settings file or a heightmap (through the CLI, with a
// timeout: a reader that blocks fails the test instead of hanging it).
TEST(StudyCli, SpecialFilesAsInputsAreRefusedWithoutBlocking) {
  TempDir dir("hormodular-study-special");
  ASSERT_EQ(::mkfifo((dir.path() / "fifo.xml").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo((dir.path() / "fifo.csv").c_str(), 0600), 0);
  fs::create_directories(dir.path() / "folder.json");
  const std::string fifo = (dir.path() / "fifo.xml").string();
  auto study = [&](const std::string& file) {
    return testing::runShell("timeout 60 " + kEvolveBinary + " study " + file + " -o " + (dir.path() / "out").string());
  };
  auto refused = [&](const std::string& file, const std::string& message) {
    const auto r = study(file);
    EXPECT_EQ(r.exitCode, 1) << file << ": " << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << file << ": " << r.out;
    EXPECT_FALSE(fs::exists(dir.path() / "out"));
  };
  refused(fifo, fifo + ": is a FIFO, not a file");
  refused("/dev/zero", "/dev/zero: is a device, not a file");
  refused((dir.path() / "folder.json").string(), "folder.json");
  const std::vector<std::pair<std::string, std::function<void(nlohmann::json&)>>> inside = {
      {"robots", [&](nlohmann::json& j) { j["robots"] = {fifo}; }},
      {"/dev/zero", [&](nlohmann::json& j) { j["robots"] = {"/dev/zero"}; }},
      {"options.settings",
       [&](nlohmann::json& j) {
         j["options"] = {{"settings", fifo}};
       }},
      {"terrains",
       [&](nlohmann::json& j) { j["terrains"] = {"heightmap:" + (dir.path() / "fifo.csv").string() + ":1:1:0.01"}; }},
  };
  // A FIFO for the database of a study to resume, or to report.
  fs::create_directories(dir.path() / "fifo-study");
  ASSERT_EQ(::mkfifo((dir.path() / "fifo-study" / kDatabaseFile).c_str(), 0600), 0);
  const fs::path good = writeStudy(dir, smallStudy());
  for (const std::string& command :
       {"study " + good.string() + " -o " + (dir.path() / "fifo-study").string() + " --resume",
        "study report " + (dir.path() / "fifo-study").string()}) {
    const auto r = testing::runShell("timeout 60 " + kEvolveBinary + " " + command);
    EXPECT_EQ(r.exitCode, 1) << command << ": " << r.out;
    EXPECT_NE(r.out.find("study.sqlite: no study database here"), std::string::npos) << command << ": " << r.out;
  }
  for (const auto& [what, edit] : inside) {
    nlohmann::json j = smallStudy();
    edit(j);
    const fs::path file = writeStudy(dir, j);
    const auto r = study(file.string());
    EXPECT_EQ(r.exitCode, 1) << what << ": " << r.out;
    EXPECT_TRUE(r.out.find("is a FIFO, not a file") != std::string::npos ||
                r.out.find("is a device, not a file") != std::string::npos)
        << what << ": " << r.out;
    EXPECT_FALSE(fs::exists(dir.path() / "out"));
  }
}

TEST(Study, AResumedStudyRefusesAnInputThatChangedNamingTheFile) {
  TempDir dir("hormodular-study");
  fs::copy_file(kRobots + "multidof-7-tripod.xml", dir.path() / "tripod.xml");
  writeAll(dir.path() / "ground.csv", "0,0.5,0\n0.5,1,0.5\n0,0.5,0\n");
  writeAll(dir.path() / "settings.json", "{\"timestep_s\": 0.002}");
  nlohmann::json j = smallStudy();
  j["robots"] = {"tripod.xml"};
  j["gait_models"] = {"sinusoid"};
  j["terrains"] = {"flat", "heightmap:ground.csv:1:1:0.005"};
  j["seeds"] = {3};
  j["evolve"] = {{"population", 5}, {"generations", 1}, {"eval_time", 0.2}};
  j["options"] = {{"settings", "settings.json"}};
  const fs::path file = writeStudy(dir, j);
  const pagmo::bfe evaluator(ThreadEvaluator{1, nullptr});
  StudyRunOptions resume;
  resume.resume = true;
  runStudy(readStudyFile(file), dir.path() / "out", evaluator, StudyRunOptions{});
  const std::string before = testing::studyTablesOf(dir.path() / "out" / kDatabaseFile);
  runStudy(readStudyFile(file), dir.path() / "out", evaluator, resume);  // the same inputs: resumes
  struct Change {
    fs::path file;
    std::string key, edit;
  };
  for (const Change& c :
       std::vector<Change>{{dir.path() / "ground.csv", "terrains[1]", "0,0.5,0\n0.5,0.9,0.5\n0,0.5,0\n"},
                           {dir.path() / "settings.json", "options.settings", "{\"timestep_s\": 0.001}"},
                           {dir.path() / "tripod.xml", "robots[0]", ""}}) {
    const std::string original = readAll(c.file);
    writeAll(c.file, c.edit.empty() ? original + "\n<!-- edited -->\n" : c.edit);
    const std::string error = runError([&] { runStudy(readStudyFile(file), dir.path() / "out", evaluator, resume); });
    EXPECT_EQ(
        error.rfind(c.file.string() + ": (" + c.key + " of " + file.string() + ") changed since the study began", 0),
        0u)
        << error;
    EXPECT_EQ(testing::studyTablesOf(dir.path() / "out" / kDatabaseFile), before);
    writeAll(c.file, original);
  }
}

struct StudyResult {
  std::vector<std::tuple<std::int64_t, std::int64_t, std::int64_t, double, double, double, double>> generations;
  std::vector<std::tuple<std::int64_t, std::string, double, std::int64_t>> runs;
  std::vector<std::pair<std::int64_t, std::string>> genotypes;
  bool operator==(const StudyResult&) const = default;
};

// Everything but the times, which are all that may differ between two runs of a study.
StudyResult resultOf(const fs::path& folder) {
  Database db(folder / kDatabaseFile, Database::Mode::ReadOnly);
  StudyResult r;
  Statement g = db.prepare(
      "SELECT run_id, generation, evaluations, best_cm_s, median_cm_s, mean_cm_s, worst_cm_s FROM generations ORDER BY "
      "run_id, generation");
  while (g.step())
    r.generations.emplace_back(g.integer(0), g.integer(1), g.integer(2), g.real(3), g.real(4), g.real(5), g.real(6));
  Statement s = db.prepare("SELECT id, status, best_cm_s, evaluations FROM runs ORDER BY id");
  while (s.step()) r.runs.emplace_back(s.integer(0), s.text(1), s.real(2), s.integer(3));
  Statement b = db.prepare("SELECT run_id, genotype FROM best_genotypes ORDER BY run_id");
  while (b.step()) r.genotypes.emplace_back(b.integer(0), b.text(1));
  return r;
}

// A study of several objectives scores each run by its front's hypervolume and compares cells on it.
TEST(Study, AStudyOfObjectivesComparesItsCellsByHypervolume) {
  TempDir dir("hormodular-study");
  nlohmann::json j = smallStudy();
  j["evolve"] = {
      {"population", 8}, {"generations", 2}, {"eval_time", 1}, {"objectives", {"speed", "cost-of-transport"}}};
  const StudyDefinition d = readStudyFile(writeStudy(dir, j));
  EXPECT_EQ(d.base.algorithm, "nsga2");
  EXPECT_NE(d.fingerprint().find("\"objectives\": \"speed,cost-of-transport\""), std::string::npos);
  runStudy(d, dir.path() / "out", pagmo::bfe(ThreadEvaluator{2, nullptr}), StudyRunOptions{});
  const StudyResult result = resultOf(dir.path() / "out");
  ASSERT_EQ(result.runs.size(), 4u);
  const StudyReport report = readStudyReport(dir.path() / "out");
  EXPECT_EQ(report.fitness, "hypervolume of speed,cost-of-transport");
  EXPECT_NE(reportText(report).find("best hypervolume of speed,cost-of-transport over the seeds"), std::string::npos)
      << reportText(report);
  // Each run's score is the hypervolume its folder's summary reports.
  for (const auto& cell : d.cells)
    for (const unsigned seed : d.seeds) {
      const auto summary =
          nlohmann::json::parse(readAll(dir.path() / "out/runs" / cell.name / std::to_string(seed) / "summary.json"));
      const double hypervolume = summary.at("hypervolume").get<double>();
      EXPECT_GT(hypervolume, 0);
      bool found = false;
      for (const auto& run : report.cells.at(&cell - d.cells.data()).runs) found = found || run.bestCmS == hypervolume;
      EXPECT_TRUE(found) << cell.name << " " << seed;
    }
  EXPECT_EQ(report.comparisons.size(), 1u);
  // Objectives with a fitness, a bad list, or body cells beside them are refused naming the key.
  const std::pair<std::function<void(nlohmann::json&)>, std::string> refused[] = {
      {[](nlohmann::json& k) { k["evolve"]["fitness"] = "turn"; }, "\"evolve.objectives\": give it or"},
      {[](nlohmann::json& k) { k["evolve"]["objectives"] = {"speed"}; }, "one objective is a --fitness"},
      {[](nlohmann::json& k) {
         k["evolve"]["objectives"] = {"speed", "speed"};
       },
       "speed is given twice"},
      {[](nlohmann::json& k) { k["evolve"]["objectives"] = 3; }, "\"evolve.objectives\": must be a list"},
      {[](nlohmann::json& k) { k["evolve"]["algorithm"] = "de"; }, "de optimises one objective"},
      {[](nlohmann::json& k) {
         k["bodies"] = {{{"name", "b"}}};
       },
       "a body cell has one score"},
  };
  for (const auto& [edit, message] : refused) {
    nlohmann::json k = j;
    edit(k);
    const std::string error = errorOf(writeStudy(dir, k, "refused.json"));
    EXPECT_NE(error.find(message), std::string::npos) << k.dump() << "\n" << error;
  }
}

TEST(Study, EveryRunIsTheEvolveRunOfItsCellAndSeedAndTheDatabaseHoldsItAll) {
  TempDir dir("hormodular-study");
  const StudyDefinition d = readStudyFile(writeStudy(dir, smallStudy()));
  const pagmo::bfe evaluator(ThreadEvaluator{2, nullptr});
  std::vector<StudyProgress> progress;
  StudyRunOptions options;
  options.progress = [&](const StudyProgress& p) { progress.push_back(p); };
  runStudy(d, dir.path() / "out", evaluator, options);
  const StudyResult result = resultOf(dir.path() / "out");
  ASSERT_EQ(result.runs.size(), 4u);
  ASSERT_EQ(result.generations.size(), 12u);  // generations 0, 1, 2 of each run
  ASSERT_EQ(result.genotypes.size(), 4u);
  EXPECT_TRUE(fs::is_regular_file(dir.path() / "out/study.json"));
  std::vector<std::pair<std::size_t, std::size_t>> finished;  // runs and cells done as each run finished
  for (const auto& p : progress)
    if (p.runFinished) finished.emplace_back(p.runsDone, p.cellsDone);
  EXPECT_EQ(finished, (std::vector<std::pair<std::size_t, std::size_t>>{{1, 0}, {2, 1}, {3, 1}, {4, 2}}));
  // Every run by hand, as `evolve` makes it: the same run folder (every file, the times aside) and
  // the same speeds in the database, bit for bit.
  std::optional<EvolutionRun> byHand;  // the last: the cpg cell's seed 4
  for (std::size_t i = 0; i < 4; ++i) {
    const StudyCell& cell = d.cells[i / 2];
    const unsigned seed = d.seeds[i % 2];
    const fs::path folder = dir.path() / ("by-hand-" + std::to_string(i));
    byHand.emplace(
        EvolutionRun::create(folder, kRobots + "multidof-7-tripod.xml", d.configFor(cell, seed), false, evaluator));
    byHand->run();
    EXPECT_EQ(testing::studyFilesOf(dir.path() / "out/runs" / cell.name / std::to_string(seed)),
              testing::studyFilesOf(folder))
        << cell.name << " seed " << seed;
    EXPECT_EQ(std::get<1>(result.runs[i]), "done");
    EXPECT_EQ(std::get<2>(result.runs[i]), 100 * byHand->bestSpeed());
    for (std::size_t g = 0; g < 3; ++g) {
      EXPECT_EQ(std::get<3>(result.generations[3 * i + g]), byHand->log()[g].best);
      EXPECT_EQ(std::get<4>(result.generations[3 * i + g]), byHand->log()[g].median);
      EXPECT_EQ(std::get<5>(result.generations[3 * i + g]), byHand->log()[g].mean);
      EXPECT_EQ(std::get<6>(result.generations[3 * i + g]), byHand->log()[g].worst);
    }
    EXPECT_EQ(result.genotypes[i].second, formatGenotype(byHand->best()));
  }

  // The database passes SQLite's own check, and the report reads it.
  Database db(dir.path() / "out" / kDatabaseFile, Database::Mode::ReadOnly);
  Statement check = db.prepare("PRAGMA integrity_check");
  ASSERT_TRUE(check.step());
  EXPECT_EQ(check.text(0), "ok");
  const StudyReport report = readStudyReport(dir.path() / "out");
  ASSERT_EQ(report.cells.size(), 2u);
  EXPECT_EQ(report.runsDone, 4u);
  EXPECT_EQ(report.cells[1].max, 100 * byHand->bestSpeed());
  // Evaluations to 90 %: those done when the best so far first reached 90 % of the run's best.
  unsigned long to90 = 0;
  double bestSoFar = -1e300;
  for (const auto& r : byHand->log()) {
    bestSoFar = std::max(bestSoFar, r.best);
    if (bestSoFar >= 0.9 * 100 * byHand->bestSpeed()) {
      to90 = r.evaluations;
      break;
    }
  }
  ASSERT_EQ(report.cells[1].runs.size(), 2u);
  EXPECT_EQ(report.cells[1].runs[1].seed, 4u);
  EXPECT_EQ(report.cells[1].runs[1].evaluationsTo90, to90);
  EXPECT_GT(to90, 0u);
  ASSERT_EQ(report.comparisons.size(), 1u);
  EXPECT_EQ(report.comparisons[0].a, "multidof-7-tripod/sinusoid/flat");
  const auto json = reportJson(report);
  EXPECT_EQ(json["cells"][1]["runs"][1]["seed"], 4);
  EXPECT_EQ(json["cells"][1]["max_cm_s"].get<double>(), 100 * byHand->bestSpeed());
  EXPECT_TRUE(json["comparisons"][0].contains("p_value"));
  EXPECT_TRUE(json["comparisons"][0].contains("a12"));
}

TEST(Study, RefusesFoldersAndDatabasesThatAreNotItsOwnAndLosesNothing) {
  TempDir dir("hormodular-study");
  const StudyDefinition d = readStudyFile(writeStudy(dir, smallStudy()));
  const pagmo::bfe evaluator(ThreadEvaluator{1, nullptr});
  StudyRunOptions fresh, resume;
  resume.resume = true;
  // A folder holding something else.
  fs::create_directories(dir.path() / "busy");
  writeAll(dir.path() / "busy/notes.txt", "mine");
  EXPECT_NE(runError([&] {
              runStudy(d, dir.path() / "busy", evaluator, fresh);
            }).find("is not empty and holds no study (notes.txt)"),
            std::string::npos);
  EXPECT_EQ(readAll(dir.path() / "busy/notes.txt"), "mine");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path() / "busy"), fs::directory_iterator()), 1);
  // --resume of a folder without a study.
  EXPECT_NE(runError([&] { runStudy(d, dir.path() / "busy", evaluator, resume); }).find("holds no study"),
            std::string::npos);
  // A finished study: started again it is refused, its database untouched.
  runStudy(d, dir.path() / "out", evaluator, fresh);
  const std::string before = testing::studyTablesOf(dir.path() / "out" / kDatabaseFile);
  EXPECT_NE(runError([&] { runStudy(d, dir.path() / "out", evaluator, fresh); }).find("already holds a study"),
            std::string::npos);
  EXPECT_EQ(testing::studyTablesOf(dir.path() / "out" / kDatabaseFile), before);
  // Resumed, nothing is run again.
  std::size_t reports = 0;
  resume.progress = [&](const StudyProgress&) { ++reports; };
  runStudy(d, dir.path() / "out", evaluator, resume);
  EXPECT_EQ(reports, 0u);
  EXPECT_EQ(testing::studyTablesOf(dir.path() / "out" / kDatabaseFile), before);
  // Another study's definition (one more seed).
  nlohmann::json other = smallStudy();
  other["seeds"] = {3, 4, 5};
  const StudyDefinition d2 = readStudyFile(writeStudy(dir, other, "other.json"));
  const std::string refused = runError([&] { runStudy(d2, dir.path() / "out", evaluator, resume); });
  EXPECT_NE(refused.find("holds another study than"), std::string::npos) << refused;
  EXPECT_NE(refused.find("\"seeds\" differs"), std::string::npos) << refused;
  EXPECT_EQ(testing::studyTablesOf(dir.path() / "out" / kDatabaseFile), before);
  // A database from a newer schema, and a file that is no database.
  {
    Database db(dir.path() / "out" / kDatabaseFile, Database::Mode::ReadWrite);
    db.exec("PRAGMA user_version = 99");
  }
  const std::string newer = runError([&] { runStudy(d, dir.path() / "out", evaluator, resume); });
  EXPECT_NE(newer.find("made by a newer hormodular (study schema 99"), std::string::npos) << newer;
  EXPECT_NE(runError([&] { readStudyReport(dir.path() / "out"); }).find("newer"), std::string::npos);
  fs::create_directories(dir.path() / "junk");
  writeAll(dir.path() / "junk" / kDatabaseFile, "not a database at all, just text that is long enough to be read");
  EXPECT_NE(runError([&] { readStudyReport(dir.path() / "junk"); }).find("study.sqlite"), std::string::npos);
}

// Round 3 recorded the robots' content but no other input's: its studies still resume.
TEST(Study, ARound3StudyResumesWithItsStudyFile) {
  TempDir dir("hormodular-study");
  const std::string shipped = std::string(HORMODULAR_SOURCE_DIR) + "/studies/";
  fs::create_directories(dir.path() / "old");
  fs::copy_file(shipped + "sine-vs-cpg-results/study.sqlite", dir.path() / "old" / kDatabaseFile);
  const std::string before = testing::studyTablesOf(dir.path() / "old" / kDatabaseFile);
  ASSERT_EQ(before.find("\"inputs\""), std::string::npos) << "not a round-3 database";
  std::size_t reports = 0;
  StudyRunOptions resume;
  resume.resume = true;
  resume.progress = [&](const StudyProgress&) { ++reports; };
  runStudy(readStudyFile(shipped + "sine-vs-cpg.json"), dir.path() / "old", pagmo::bfe(ThreadEvaluator{1, nullptr}),
           resume);
  EXPECT_EQ(reports, 0u);  // every run is done
  EXPECT_EQ(testing::studyTablesOf(dir.path() / "old" / kDatabaseFile), before);
}

int countGenerations(const fs::path& database) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(database.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    return 0;
  }
  sqlite3_stmt* s = nullptr;
  int count = 0;
  if (sqlite3_prepare_v2(db, "SELECT count(*) FROM generations", -1, &s, nullptr) == SQLITE_OK &&
      sqlite3_step(s) == SQLITE_ROW)
    count = sqlite3_column_int(s, 0);
  sqlite3_finalize(s);
  sqlite3_close(db);
  return count;
}

TEST(StudyCli, AKillMinus9CostsOnlyTheTimeAndTheReportGivesTheStatistics) {
  TempDir dir("hormodular-study-cli");
  nlohmann::json j = smallStudy();
  j["evolve"] = {{"population", 6}, {"generations", 6}, {"eval_time", 2}};
  const fs::path file = writeStudy(dir, j);
  const std::string reference = (dir.path() / "reference").string(), killed = (dir.path() / "killed").string();
  const auto first = testing::runShell(kEvolveBinary + " study " + file.string() + " -o " + reference + " --workers 2");
  ASSERT_EQ(first.exitCode, 0) << first.out;
  EXPECT_NE(first.out.find("study small: 4 of 4 runs done"), std::string::npos) << first.out;

  // Killed in the middle of the second run (generation 2 of seed 4).
  ASSERT_TRUE(testing::killWhen(kEvolveBinary, {"study", file.string(), "-o", killed, "--workers", "1"}, [&] {
    return countGenerations(fs::path(killed) / kDatabaseFile) >= 10;
  })) << "the study finished before it could be killed";
  {
    Database db(fs::path(killed) / kDatabaseFile, Database::Mode::ReadOnly);
    Statement check = db.prepare("PRAGMA integrity_check");
    ASSERT_TRUE(check.step());
    EXPECT_EQ(check.text(0), "ok");
  }
  const auto again = testing::runShell(kEvolveBinary + " study " + file.string() + " -o " + killed);
  EXPECT_EQ(again.exitCode, 1);
  EXPECT_NE(again.out.find("already holds a study: continue it with --resume"), std::string::npos) << again.out;
  const auto resumed = testing::runShell(kEvolveBinary + " study " + file.string() + " -o " + killed + " --resume");
  ASSERT_EQ(resumed.exitCode, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("resuming multidof-7-tripod/sinusoid/flat seed 4"), std::string::npos) << resumed.out;
  EXPECT_EQ(testing::studyFilesOf(killed), testing::studyFilesOf(reference));

  // The report, as text, as JSON and with its plots.
  const auto text = testing::runShell(kEvolveBinary + " study report " + killed);
  ASSERT_EQ(text.exitCode, 0) << text.out;
  EXPECT_NE(text.out.find("multidof-7-tripod/cpg/flat"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("Mann-Whitney"), std::string::npos) << text.out;
  const auto json = testing::runShell(kEvolveBinary + " study report " + killed + " --json 2>/dev/null");
  ASSERT_EQ(json.exitCode, 0) << json.out;
  const auto parsed = nlohmann::json::parse(json.out);
  EXPECT_EQ(parsed["cells"].size(), 2u);
  EXPECT_EQ(parsed["comparisons"][0]["b"], "multidof-7-tripod/cpg/flat");
  // The statistics, computed here from the database's rows by hand: two runs a cell, so the median
  // is their mean, the quartiles a quarter of the way in, U the pairs won (plus half the ties) and
  // the exact p-value twice the smaller tail over the 6 ways to split the 4 runs.
  std::vector<std::vector<double>> speeds(2);
  {
    Database db(fs::path(killed) / kDatabaseFile, Database::Mode::ReadOnly);
    Statement s = db.prepare("SELECT cell_id, best_cm_s FROM runs ORDER BY id");
    while (s.step()) speeds.at(static_cast<std::size_t>(s.integer(0) - 1)).push_back(s.real(1));
  }
  for (std::size_t c = 0; c < 2; ++c) {
    ASSERT_EQ(speeds[c].size(), 2u);
    const double low = std::min(speeds[c][0], speeds[c][1]), high = std::max(speeds[c][0], speeds[c][1]);
    const auto& cell = parsed["cells"][c];
    EXPECT_DOUBLE_EQ(cell["median_cm_s"].get<double>(), (low + high) / 2);
    EXPECT_DOUBLE_EQ(cell["q1_cm_s"].get<double>(), low + 0.25 * (high - low));
    EXPECT_DOUBLE_EQ(cell["q3_cm_s"].get<double>(), low + 0.75 * (high - low));
    EXPECT_EQ(cell["min_cm_s"].get<double>(), low);
    EXPECT_EQ(cell["max_cm_s"].get<double>(), high);
  }
  auto wins = [](const std::vector<double>& a, const std::vector<double>& b) {
    double u = 0;
    for (const double x : a)
      for (const double y : b) u += x > y ? 1 : x == y ? 0.5 : 0;
    return u;
  };
  const double u = wins(speeds[0], speeds[1]);
  EXPECT_EQ(parsed["comparisons"][0]["u"].get<double>(), u);
  const std::vector<double> pooled{speeds[0][0], speeds[0][1], speeds[1][0], speeds[1][1]};
  int atMost = 0, atLeast = 0, splits = 0;
  for (int i = 0; i < 4; ++i)
    for (int k = i + 1; k < 4; ++k) {
      std::vector<double> a{pooled[i], pooled[k]}, b;
      for (int m = 0; m < 4; ++m)
        if (m != i && m != k) b.push_back(pooled[m]);
      const double split = wins(a, b);
      atMost += split <= u;
      atLeast += split >= u;
      ++splits;
    }
  EXPECT_TRUE(parsed["comparisons"][0]["exact"].get<bool>());
  EXPECT_DOUBLE_EQ(parsed["comparisons"][0]["p_value"].get<double>(),
                   std::min(1.0, 2.0 * std::min(atMost, atLeast) / splits));
  EXPECT_DOUBLE_EQ(parsed["comparisons"][0]["a12"].get<double>(), u / 4);
  const std::string reportDir = (dir.path() / "report").string();
  const auto withPlots = testing::runShell(kEvolveBinary + " study report " + killed + " -o " + reportDir);
  ASSERT_EQ(withPlots.exitCode, 0) << withPlots.out;
  EXPECT_EQ(readAll(reportDir + "/report.txt"), text.out);
  if (hormodular::testing::toolForCheck("gnuplot", "the report's plots")) {
    EXPECT_GT(fs::file_size(reportDir + "/speeds.png"), 1000u);
    EXPECT_GT(fs::file_size(reportDir + "/fitness-multidof-7-tripod.png"), 1000u);
  }
  // A report folder holding other files is refused, and they stay.
  writeAll(dir.path() / "mine.txt", "x");
  const auto refused = testing::runShell(kEvolveBinary + " study report " + killed + " -o " + dir.path().string());
  EXPECT_EQ(refused.exitCode, 1) << refused.out;
  EXPECT_EQ(readAll(dir.path() / "mine.txt"), "x");
  // … before anything is printed (regression: the report came out, then the refusal).
  EXPECT_EQ(refused.out.rfind("error: ", 0), 0u) << refused.out;
  // Nor is the study folder, its runs/ or its database: the report never writes over what it reads.
  const std::string tables = testing::studyTablesOf(fs::path(killed) / kDatabaseFile);
  for (const std::string& over : {killed, killed + "/runs", killed + "/study.sqlite", killed + "/runs/."}) {
    const auto r = testing::runShell(kEvolveBinary + " study report " + killed + " -o " + over);
    EXPECT_EQ(r.exitCode, 1) << over << ": " << r.out;
    EXPECT_EQ(r.out.rfind("error: ", 0), 0u) << r.out;
  }
  EXPECT_EQ(testing::studyTablesOf(fs::path(killed) / kDatabaseFile), tables);
  EXPECT_TRUE(fs::is_regular_file(fs::path(killed) / "runs/multidof-7-tripod/cpg/flat/4/checkpoint.bin"));
  const auto onAFile = testing::runShell(kEvolveBinary + " study report " + killed + " -o " + file.string());
  EXPECT_EQ(onAFile.exitCode, 1) << onAFile.out;
  EXPECT_EQ(onAFile.out, "error: " + file.string() + ": exists and is not a folder\n");
}

TEST(StudyCli, MpiRanksGiveTheSameStudyAsThreads) {
  if (!hormodular::testing::onPath("mpirun"))
    SKIP_UNLESS_REQUIRED("mpirun is not installed (./run deps installs openmpi-bin)");
  TempDir dir("hormodular-study-mpi");
  const fs::path file = writeStudy(dir, smallStudy());
  const std::string threads = (dir.path() / "threads").string(), mpi = (dir.path() / "mpi").string();
  const auto t = testing::runShell(kEvolveBinary + " study " + file.string() + " -o " + threads + " --workers 2");
  ASSERT_EQ(t.exitCode, 0) << t.out;
  // Two runs of each of two cells: the workers make each run's problem when it is first named.
  const auto m = testing::runShell(
      "env ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -x ASAN_OPTIONS -n 3 " +
      kEvolveBinary + " study " + file.string() + " -o " + mpi + " --mpi");
  ASSERT_EQ(m.exitCode, 0) << m.out;
  EXPECT_NE(m.out.find("MPI ranks"), std::string::npos) << m.out;
  EXPECT_EQ(testing::studyTablesOf(fs::path(mpi) / kDatabaseFile),
            testing::studyTablesOf(fs::path(threads) / kDatabaseFile));
  // A bad study file under MPI: one error, every rank stops.
  writeAll(dir.path() / "bad.json", "{\"name\": \"x\"}");
  const auto bad = testing::runShell(
      "env ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -x "
      "ASAN_OPTIONS -n 2 " +
      kEvolveBinary + " study " + (dir.path() / "bad.json").string() + " -o " + (dir.path() / "none").string() +
      " --mpi");
  EXPECT_NE(bad.exitCode, 0);
  EXPECT_NE(bad.out.find("\"robots\": missing"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(dir.path() / "none"));
}

TEST(Study, ASecondRunOfTheSameStudyFolderIsRefusedWhileTheFirstHoldsIt) {
  TempDir dir("hormodular-study");
  const StudyDefinition d = readStudyFile(writeStudy(dir, smallStudy()));
  fs::create_directories(dir.path() / "out");
  const FolderLock held(dir.path() / "out");  // as a running study holds it
  const std::string error = runError([&] {
    runStudy(d, dir.path() / "out", pagmo::bfe(ThreadEvaluator{1, nullptr}), StudyRunOptions{});
  });
  EXPECT_NE(error.find(std::to_string(::getpid())), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(dir.path() / "out" / kDatabaseFile));
}

}  // namespace
}  // namespace hormodular::study
