// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/evolve/evaluators.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>

#include "evolve/for_each_index.hpp"
#include "hormodular/error.hpp"

namespace hormodular {

pagmo::vector_double ThreadEvaluator::operator()(const pagmo::problem& problem, const pagmo::vector_double& dvs) const {
  const auto nx = problem.get_nx();
  const auto nobj = problem.get_nf();  // several with --objectives
  const size_t count = dvs.size() / nx;
  pagmo::vector_double fitness(count * nobj);
  forEachIndex(
      count, workers,
      [&] {
        // Each thread its own copy: pagmo counts the evaluations on the population's problem itself.
        return [&, local = problem](size_t i) {
          const pagmo::vector_double x(dvs.begin() + static_cast<long>(i * nx),
                                       dvs.begin() + static_cast<long>((i + 1) * nx));
          const auto f = local.fitness(x);
          std::copy(f.begin(), f.end(), fitness.begin() + static_cast<long>(i * nobj));
        };
      },
      stop.get());
  return fitness;
}

std::vector<double> evaluateGenotypes(SimulationPool& pool, const std::vector<Genotype>& genotypes,
                                      double evaluationTime, unsigned workers, const std::atomic<bool>* stop) {
  std::vector<double> speeds(genotypes.size());
  forEachIndex(
      genotypes.size(), workers,
      [&] { return [&](size_t i) { speeds[i] = openLoopSpeed(*pool.acquire(), genotypes[i], evaluationTime); }; },
      stop);
  return speeds;
}

GaitCandidate keyedCandidate(std::shared_ptr<SimulationPool> pool, const RobotPtr& robot, const Genotype& genotype,
                             const GaitModelPtr& model, Protocol protocol) {
  KeyedGait keyed = keyGenotype(robot, genotype, protocol);
  keyed.model = model;
  return {std::move(pool), genotype, std::move(keyed), robot};
}

std::vector<double> evaluateCandidates(const std::vector<GaitCandidate>& candidates, double evaluationTime,
                                       unsigned workers, const std::atomic<bool>* stop) {
  std::vector<double> speeds(candidates.size());
  forEachIndex(
      candidates.size(), workers,
      [&] {
        return [&](size_t i) {
          const GaitCandidate& c = candidates[i];
          speeds[i] = c.keyed ? hormoneSpeed(*c.pool->acquire(), c.robot, *c.keyed, c.keyed->model, TransportSettings{},
                                             evaluationTime)
                              : openLoopSpeed(*c.pool->acquire(), c.genotype, evaluationTime);
        };
      },
      stop);
  return speeds;
}

}  // namespace hormodular

PAGMO_S11N_BFE_IMPLEMENT(hormodular::ThreadEvaluator)
