// SPDX-License-Identifier: GPL-3.0-or-later
// Several objectives (evolve --objectives, docs/tasks.md): the front, its hypervolume, its files,
// and a run that resumes bit for bit whatever the workers.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "error_text.hpp"
#include "evolve/pareto_front.hpp"
#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/files.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "two_part_run.hpp"

namespace hormodular {
namespace {

namespace fs = std::filesystem;
using hormodular::testing::errorOf;

const fs::path kSource = HORMODULAR_SOURCE_DIR;
const fs::path kTripod = kSource / "robots/multidof-7-tripod.xml";

fs::path scratch(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("hormodular-objectives-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(dir);
  return dir;
}

EvolutionConfig frontConfig() {
  EvolutionConfig c;
  c.algorithm = "nsga2";
  c.population = 8;
  c.generations = 3;
  c.evaluationTime = 2;
  c.seed = 5;
  c.evaluation.objectives = parseObjectives("speed,cost-of-transport");
  return c;
}

// front.csv's rows as numbers: member, each objective's score.
std::vector<std::vector<double>> frontRows(const fs::path& folder) {
  std::istringstream csv(readTextFile(folder / kFrontFile));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "member,speed,cost-of-transport,gaits");
  std::vector<std::vector<double>> rows;
  while (std::getline(csv, line)) {
    std::vector<double> row;
    std::istringstream fields(line);
    for (std::string field; std::getline(fields, field, ',');)
      if (field.rfind("front/", 0) != 0) row.push_back(std::stod(field));
    rows.push_back(row);
  }
  return rows;
}

TEST(FrontHypervolume, IsTheAreaTheMembersDominateUpToTheReferences) {
  const std::vector<Fitness> objectives = parseObjectives("speed,cost-of-transport");
  // pagmo's objectives: −speed (m/s) and the cost. Shown: 10 cm/s at 4, 6 cm/s at 2.
  const std::vector<pagmo::vector_double> front{{-0.10, 4}, {-0.06, 2}};
  // Up to (0 cm/s, 50): 10 × (50 − 4) + 6 × (4 − 2) = 472.
  EXPECT_NEAR(frontHypervolume(front, objectives), 472, 1e-9);
  // A member that costs more than the reference, or does not move, counts nothing.
  EXPECT_NEAR(frontHypervolume({{-0.10, 4}, {-0.2, 60}, {0.01, 1}}, objectives), 460, 1e-9);
  EXPECT_EQ(frontHypervolume({}, objectives), 0);
}

TEST(Objectives, BadListsAreRefusedNamingTheOption) {
  const std::pair<const char*, const char*> cases[] = {
      {"speed", "--objectives: one objective is a --fitness; give two or more"},
      {"speed,speed", "--objectives: speed is given twice"},
      {"speed,walk", "--objectives: \"walk\" is not a fitness measure"},
      {"speed,", "--objectives: an empty fitness"},
      {"direction:nan,speed", "--objectives: the heading nan is not a finite number"},
      {"", "--objectives: the list is empty"},
  };
  for (const auto& [text, message] : cases) {
    const std::string error = errorOf([&] { parseObjectives(text); });
    EXPECT_NE(error.find(message), std::string::npos) << text << ": " << error;
  }
  EvolutionConfig c = frontConfig();
  c.population = 10;
  EXPECT_NE(errorOf([&] { validateEvolutionConfig(c); }).find("nsga2 needs a population that is a multiple of 4"),
            std::string::npos);
  c = frontConfig();
  c.algorithm = "de";
  EXPECT_NE(errorOf([&] { validateEvolutionConfig(c); }).find("de optimises one objective"), std::string::npos);
  c = EvolutionConfig{};
  c.algorithm = "nsga2";
  EXPECT_NE(errorOf([&] { validateEvolutionConfig(c); }).find("give them with --objectives"), std::string::npos);
}

TEST(Objectives, TheFrontIsNonDominatedAndEachMemberScoresWhatItsRowSays) {
  const fs::path folder = scratch("front");
  auto run = EvolutionRun::create(folder, kTripod, frontConfig(), false, pagmo::bfe(ThreadEvaluator{2}));
  run.run();
  const auto rows = frontRows(folder);
  ASSERT_GE(rows.size(), 1u);
  EXPECT_EQ(rows.size(), run.log().back().frontSize);
  for (size_t a = 0; a < rows.size(); ++a) {
    EXPECT_EQ(rows[a][0], static_cast<double>(a + 1));
    if (a > 0) {
      EXPECT_LE(rows[a][1], rows[a - 1][1]) << "by speed, fastest first";
    }
    for (size_t b = 0; b < rows.size(); ++b)  // no member is at least as fast and as cheap as another
      if (a != b) {
        EXPECT_FALSE(rows[b][1] >= rows[a][1] && rows[b][2] <= rows[a][2]) << a << " " << b;
      }
  }
  // Each member's folder holds its gait; its genes walked again, open loop as evaluated, give its row.
  const GaitProblem problem = EvolutionRun::problemInFolder(folder);
  MujocoSimulation simulation(MujocoModel::build(problem.robot(), problem.settings()));
  const auto& objectives = run.config().evaluation.objectives;
  for (size_t k = 0; k < rows.size(); ++k) {
    const fs::path member = folder / kFrontFolder / std::to_string(k + 1);
    ASSERT_TRUE(fs::is_regular_file(member / "index.txt")) << member;
    simulation.reset();
    const RunResult walked =
        openLoopRun(simulation, readGenotype(member / "gait.genotype", 7, nullptr), problem.evaluationTime());
    for (size_t o = 0; o < objectives.size(); ++o)
      EXPECT_NEAR(objectives[o].score(walked).value() * objectives[o].definition().displayScale(), rows[k][o + 1],
                  1e-9 * std::max(1.0, rows[k][o + 1]))
          << "member " << k + 1 << ", " << fitnessSpec(objectives[o]);
  }
  // The best genotype is the front's fastest; the log's best is its speed.
  EXPECT_NEAR(run.log().back().best, rows[0][1], 1e-12);
  EXPECT_EQ(readGenotype(folder / "best.genotype", 7, nullptr),
            readGenotype(folder / kFrontFolder / "1" / "gait.genotype", 7, nullptr));
  EXPECT_GT(run.log().back().hypervolume, 0);
  const std::string log = readTextFile(folder / "log.csv");
  EXPECT_EQ(log.substr(0, log.find('\n')),
            "generation,evaluations,best_cm_s,mean_cm_s,worst_cm_s,median_cm_s,elapsed_s,front_size,hypervolume");
  fs::remove_all(folder);
}

TEST(Objectives, ARunResumesBitIdenticallyWhateverTheWorkers) {
  const fs::path whole = scratch("whole"), parts = scratch("parts"), three = scratch("three");
  auto reference = EvolutionRun::create(whole, kTripod, frontConfig(), false, pagmo::bfe(ThreadEvaluator{1}));
  reference.run();
  auto resumed = hormodular::testing::runInTwoParts(parts, kTripod, frontConfig());
  hormodular::testing::expectSameRun(resumed, reference, "nsga2");
  EXPECT_EQ(readTextFile(parts / kFrontFile), readTextFile(whole / kFrontFile));
  for (size_t g = 0; g < reference.log().size(); ++g) {
    EXPECT_EQ(resumed.log()[g].hypervolume, reference.log()[g].hypervolume) << g;
    EXPECT_EQ(resumed.log()[g].frontSize, reference.log()[g].frontSize) << g;
  }
  auto parallel = EvolutionRun::create(three, kTripod, frontConfig(), false, pagmo::bfe(ThreadEvaluator{3}));
  parallel.run();
  EXPECT_EQ(readTextFile(three / kFrontFile), readTextFile(whole / kFrontFile));
  // A run of one objective keeps round 3's log columns and writes no front.
  EvolutionConfig one = frontConfig();
  one.algorithm = "de";
  one.evaluation.objectives.clear();
  one.generations = 1;
  const fs::path single = scratch("one");
  EvolutionRun::create(single, kTripod, one, false, pagmo::bfe(ThreadEvaluator{1})).run();
  const std::string log = readTextFile(single / "log.csv");
  EXPECT_EQ(log.substr(0, log.find('\n')),
            "generation,evaluations,best_cm_s,mean_cm_s,worst_cm_s,median_cm_s,elapsed_s");
  EXPECT_FALSE(fs::exists(single / kFrontFile));
  EXPECT_FALSE(fs::exists(single / kFrontFolder));
  fs::remove_all(single);
  for (const auto& dir : {whole, parts, three}) fs::remove_all(dir);
}

TEST(Objectives, MoeadRunsTheSameFrontFiles) {
  const fs::path folder = scratch("moead");
  EvolutionConfig c = frontConfig();
  c.algorithm = "moead";
  c.population = 10;
  c.generations = 2;
  auto run = EvolutionRun::create(folder, kTripod, c, false, pagmo::bfe(ThreadEvaluator{2}));
  run.run();
  EXPECT_FALSE(frontRows(folder).empty());
  EXPECT_EQ(run.config().algorithm, "moead");
  fs::remove_all(folder);
}

}  // namespace
}  // namespace hormodular
