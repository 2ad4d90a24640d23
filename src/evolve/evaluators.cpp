// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/evolve/evaluators.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>

#include "hormodular/error.hpp"

namespace hormodular {

namespace {

// Runs work(i) for i in [0, count) on up to `workers` threads, each taking the next index with its
// own worker from makeWorker(); rethrows the first failure.
template <class MakeWorker>
void forEachIndex(size_t count, unsigned workers, const MakeWorker& makeWorker,
                  const std::atomic<bool>* stop = nullptr) {
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::mutex failureLock;
  auto loop = [&] {
    auto work = makeWorker();
    for (size_t i = next++; i < count && !(stop && *stop); i = next++) {
      try {
        work(i);
      } catch (...) {
        std::lock_guard lock(failureLock);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  const unsigned threads = std::max(1u, std::min<unsigned>(workers, static_cast<unsigned>(count)));
  if (threads == 1) {
    loop();
  } else {
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t) pool.emplace_back(loop);
    for (auto& t : pool) t.join();
  }
  if (failure) std::rethrow_exception(failure);
  if (stop && *stop) throw Error("stopped before every evaluation was done");
}

}  // namespace

pagmo::vector_double ThreadEvaluator::operator()(const pagmo::problem& problem, const pagmo::vector_double& dvs) const {
  const auto nx = problem.get_nx();
  const size_t count = dvs.size() / nx;
  pagmo::vector_double fitness(count);
  forEachIndex(
      count, workers,
      [&] {
        // Each thread its own copy: pagmo counts the evaluations on the population's problem itself.
        return [&, local = problem](size_t i) {
          const pagmo::vector_double x(dvs.begin() + static_cast<long>(i * nx),
                                       dvs.begin() + static_cast<long>((i + 1) * nx));
          fitness[i] = local.fitness(x)[0];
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
