// SPDX-License-Identifier: GPL-3.0-or-later
#include "evolve/algorithms.hpp"

#include <pagmo/algorithms/bee_colony.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/sade.hpp>

#include "evolve/batch_de.hpp"

namespace hormodular {

namespace {

struct AlgorithmInfo {
  const char* name;
  unsigned minimumPopulation;
};
constexpr AlgorithmInfo kAlgorithms[] = {{"de", 5}, {"sade", 7}, {"cmaes", 5}, {"pso_gen", 2}, {"bee_colony", 2}};

}  // namespace

std::vector<std::string> knownAlgorithms() {
  std::vector<std::string> names;
  for (const auto& a : kAlgorithms) names.push_back(a.name);
  return names;
}

unsigned minimumPopulation(const std::string& algorithm) {
  for (const auto& a : kAlgorithms)
    if (algorithm == a.name) return a.minimumPopulation;
  return 0;
}

pagmo::algorithm makeAlgorithm(const EvolutionConfig& c, const pagmo::bfe& evaluator) {
  const unsigned seed = c.seed + 1;  // the population is drawn with `seed`, the algorithm with seed + 1
  if (c.algorithm == "de") {
    BatchDe de(1, 1.0, 0.9, seed);
    de.set_bfe(evaluator);
    return pagmo::algorithm(de);
  }
  if (c.algorithm == "sade") return pagmo::algorithm(pagmo::sade(1, 7, 1, 0, 0, true, seed));
  if (c.algorithm == "cmaes") return pagmo::algorithm(pagmo::cmaes(1, -1, -1, -1, -1, 0.5, 0, 0, true, true, seed));
  if (c.algorithm == "pso_gen") {
    pagmo::pso_gen pso(1, 0.7298, 2.05, 2.05, 0.5, 5, 2, 4, true, seed);
    pso.set_bfe(evaluator);
    return pagmo::algorithm(pso);
  }
  if (c.algorithm == "bee_colony") return pagmo::algorithm(pagmo::bee_colony(1, 20, seed));
  throw Error("unknown algorithm \"" + c.algorithm + "\"");
}

void attachEvaluator(pagmo::algorithm& algorithm, const pagmo::bfe& evaluator) {
  if (auto* de = algorithm.extract<BatchDe>()) de->set_bfe(evaluator);
  if (auto* pso = algorithm.extract<pagmo::pso_gen>()) pso->set_bfe(evaluator);
}

}  // namespace hormodular
