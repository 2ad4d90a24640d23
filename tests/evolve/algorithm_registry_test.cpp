// SPDX-License-Identifier: GPL-3.0-or-later
// An evolution algorithm defined only here — one EvolutionAlgorithm, one
// registerEvolutionAlgorithm() — runs an evolution by name and resumes it bit for bit; the
// registry refuses what it should.
#include <gtest/gtest.h>
#include <unistd.h>

#include <pagmo/algorithms/sga.hpp>

#include "hormodular/evolve/algorithms.hpp"
#include "two_part_run.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

// pagmo's simple genetic algorithm, one generation per call (pagmo serialises it, so its
// checkpoints resume).
class Genetic final : public EvolutionAlgorithm {
 public:
  std::string name() const override { return "genetic"; }
  std::string help() const override { return "pagmo's simple genetic algorithm (a test's own)"; }
  unsigned minimumPopulation() const override { return 4; }
  pagmo::algorithm make(unsigned seed, const pagmo::bfe&) const override {
    return pagmo::algorithm(pagmo::sga(1, 0.9, 1.0, 0.1, 1.0, 2, "exponential", "polynomial", "tournament", seed));
  }
};

class Nameless final : public EvolutionAlgorithm {
 public:
  std::string name() const override { return ""; }
  std::string help() const override { return "no name"; }
  unsigned minimumPopulation() const override { return 1; }
  pagmo::algorithm make(unsigned, const pagmo::bfe&) const override { return pagmo::algorithm(pagmo::sga()); }
};

void registerGenetic() {
  static const bool registered = [] {
    registerEvolutionAlgorithm(std::make_shared<Genetic>());
    return true;
  }();
  ASSERT_TRUE(registered);
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("hormodular-algorithms-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(AlgorithmRegistry, ANewAlgorithmIsFoundByNameAndRefusedTwice) {
  registerGenetic();
  EXPECT_EQ(evolutionAlgorithms().namesText(), "bee_colony, cmaes, de, genetic, moead, nsga2, pso_gen or sade");
  EXPECT_EQ(minimumPopulation("genetic"), 4u);
  EXPECT_EQ(minimumPopulation("no-such"), 0u);
  EXPECT_THROW(registerEvolutionAlgorithm(std::make_shared<Genetic>()), Error);
  EXPECT_THROW(registerEvolutionAlgorithm(std::make_shared<Nameless>()), Error);
  EXPECT_NE(evolutionAlgorithms().helpText().find("genetic: pagmo's simple genetic algorithm"), std::string::npos);
}

TEST(AlgorithmRegistry, ItEvolvesAndResumesByName) {
  registerGenetic();
  EvolutionConfig c;
  c.algorithm = "genetic";
  c.population = 6;
  c.generations = 3;
  c.evaluationTime = 1;
  c.seed = 5;
  const auto robotFile = kSource / "robots/kusanagi-2.xml";
  const auto whole = scratch("whole");
  auto reference = EvolutionRun::create(whole, robotFile, c, false, pagmo::bfe(ThreadEvaluator{1}));
  reference.run();
  EXPECT_NE(readTextFile(whole / "run.json").find("\"algorithm\": \"genetic\""), std::string::npos);
  const auto folder = scratch("run");
  const EvolutionRun resumed = testing::runInTwoParts(folder, robotFile, c);
  testing::expectSameRun(resumed, reference, "genetic");
  c.population = 3;
  EXPECT_THROW(EvolutionRun::create(scratch("small"), robotFile, c, false, pagmo::bfe(ThreadEvaluator{1})), Error);
  std::filesystem::remove_all(whole);
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace hormodular
