// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/evolve/algorithms.hpp"

#include <pagmo/algorithms/bee_colony.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/moead.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/sade.hpp>

#include "evolve/batch_de.hpp"

namespace hormodular {

namespace {

class De final : public EvolutionAlgorithm {
 public:
  std::string name() const override { return "de"; }
  std::string help() const override { return "differential evolution, rand/1/bin, F=1, CR=0.9 (the default)"; }
  unsigned minimumPopulation() const override { return 5; }
  pagmo::algorithm make(unsigned seed, const pagmo::bfe& evaluator) const override {
    BatchDe de(1, 1.0, 0.9, seed);
    de.set_bfe(evaluator);
    return pagmo::algorithm(de);
  }
  void attachEvaluator(pagmo::algorithm& algorithm, const pagmo::bfe& evaluator) const override {
    if (auto* de = algorithm.extract<BatchDe>()) de->set_bfe(evaluator);
  }
};

class Sade final : public EvolutionAlgorithm {
 public:
  std::string name() const override { return "sade"; }
  std::string help() const override { return "self-adaptive differential evolution (pagmo's sade)"; }
  unsigned minimumPopulation() const override { return 7; }
  pagmo::algorithm make(unsigned seed, const pagmo::bfe&) const override {
    return pagmo::algorithm(pagmo::sade(1, 7, 1, 0, 0, true, seed));
  }
};

class Cmaes final : public EvolutionAlgorithm {
 public:
  std::string name() const override { return "cmaes"; }
  std::string help() const override { return "covariance matrix adaptation (pagmo's cmaes, sigma 0.5)"; }
  unsigned minimumPopulation() const override { return 5; }
  pagmo::algorithm make(unsigned seed, const pagmo::bfe&) const override {
    return pagmo::algorithm(pagmo::cmaes(1, -1, -1, -1, -1, 0.5, 0, 0, true, true, seed));
  }
};

class PsoGen final : public EvolutionAlgorithm {
 public:
  std::string name() const override { return "pso_gen"; }
  std::string help() const override {
    return "generational particle swarm (its resumed runs differ: pagmo keeps no velocities)";
  }
  unsigned minimumPopulation() const override { return 2; }
  pagmo::algorithm make(unsigned seed, const pagmo::bfe& evaluator) const override {
    pagmo::pso_gen pso(1, 0.7298, 2.05, 2.05, 0.5, 5, 2, 4, true, seed);
    pso.set_bfe(evaluator);
    return pagmo::algorithm(pso);
  }
  void attachEvaluator(pagmo::algorithm& algorithm, const pagmo::bfe& evaluator) const override {
    if (auto* pso = algorithm.extract<pagmo::pso_gen>()) pso->set_bfe(evaluator);
  }
};

class BeeColony final : public EvolutionAlgorithm {
 public:
  std::string name() const override { return "bee_colony"; }
  std::string help() const override { return "artificial bee colony (pagmo's bee_colony, limit 20)"; }
  unsigned minimumPopulation() const override { return 2; }
  pagmo::algorithm make(unsigned seed, const pagmo::bfe&) const override {
    return pagmo::algorithm(pagmo::bee_colony(1, 20, seed));
  }
};

// Several objectives (evolve --objectives): the non-dominated sorting genetic algorithm.
class Nsga2 final : public EvolutionAlgorithm {
 public:
  std::string name() const override { return "nsga2"; }
  std::string help() const override {
    return "NSGA-II for several objectives (pagmo's nsga2, crossover 0.95, mutation 0.01; the default of "
           "--objectives)";
  }
  unsigned minimumPopulation() const override { return 8; }
  bool multiObjective() const override { return true; }
  std::string populationProblem(unsigned population) const override {
    return population % 4 == 0 ? "" : "nsga2 needs a population that is a multiple of 4";
  }
  pagmo::algorithm make(unsigned seed, const pagmo::bfe& evaluator) const override {
    pagmo::nsga2 nsga2(1, 0.95, 10., 0.01, 50., seed);
    nsga2.set_bfe(evaluator);
    return pagmo::algorithm(nsga2);
  }
  void attachEvaluator(pagmo::algorithm& algorithm, const pagmo::bfe& evaluator) const override {
    if (auto* nsga2 = algorithm.extract<pagmo::nsga2>()) nsga2->set_bfe(evaluator);
  }
};

// Several objectives by decomposition (pagmo's moead: grid weights, Tchebycheff, 8 neighbours).
class Moead final : public EvolutionAlgorithm {
 public:
  std::string name() const override { return "moead"; }
  std::string help() const override {
    return "MOEA/D for several objectives (pagmo's moead: grid weights, Tchebycheff, 8 neighbours)";
  }
  unsigned minimumPopulation() const override { return 9; }
  bool multiObjective() const override { return true; }
  pagmo::algorithm make(unsigned seed, const pagmo::bfe&) const override {
    return pagmo::algorithm(pagmo::moead(1, "grid", "tchebycheff", 8, 1., 0.5, 20., 0.9, 2, true, seed));
  }
};

EvolutionAlgorithmRegistry& registry() {
  static EvolutionAlgorithmRegistry algorithms(
      "evolution algorithm",
      {std::make_shared<De>(), std::make_shared<Sade>(), std::make_shared<Cmaes>(), std::make_shared<PsoGen>(),
       std::make_shared<BeeColony>(), std::make_shared<Nsga2>(), std::make_shared<Moead>()});
  return algorithms;
}

}  // namespace

const EvolutionAlgorithmRegistry& evolutionAlgorithms() {
  return registry();
}

void registerEvolutionAlgorithm(std::shared_ptr<const EvolutionAlgorithm> algorithm) {
  registry().add(std::move(algorithm));
}

std::vector<std::string> knownAlgorithms() {
  return evolutionAlgorithms().names();
}

unsigned minimumPopulation(const std::string& algorithm) {
  const auto found = evolutionAlgorithms().find(algorithm);
  return found ? found->minimumPopulation() : 0;
}

pagmo::algorithm makeAlgorithm(const EvolutionConfig& c, const pagmo::bfe& evaluator) {
  const unsigned seed = c.seed + 1;  // the population is drawn with `seed`, the algorithm with seed + 1
  return evolutionAlgorithms().get(c.algorithm, "the algorithm")->make(seed, evaluator);
}

void attachEvaluator(const EvolutionConfig& c, pagmo::algorithm& algorithm, const pagmo::bfe& evaluator) {
  evolutionAlgorithms().get(c.algorithm, "the algorithm")->attachEvaluator(algorithm, evaluator);
}

}  // namespace hormodular
