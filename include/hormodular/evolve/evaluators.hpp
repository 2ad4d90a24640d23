// SPDX-License-Identifier: GPL-3.0-or-later
// Batch evaluators: a batch of decision vectors in, their fitnesses out, in the same order
// whatever the number of workers — which is what keeps evolution reproducible.
#pragma once

#include <atomic>
#include <memory>
#include <pagmo/bfe.hpp>
#include <pagmo/problem.hpp>
#include <vector>

#include "hormodular/evolve/gait_problem.hpp"

namespace hormodular {

// N threads, each simulating with its own MuJoCo data; dynamic scheduling.
struct ThreadEvaluator {
  ThreadEvaluator() = default;
  explicit ThreadEvaluator(unsigned workerCount, std::shared_ptr<std::atomic<bool>> stopFlag = nullptr)
      : workers(workerCount), stop(std::move(stopFlag)) {}
  unsigned workers = 1;
  // When it becomes true no further evaluation starts and the batch throws Error (Ctrl-C from
  // Python). Not part of a checkpoint.
  std::shared_ptr<std::atomic<bool>> stop;
  pagmo::vector_double operator()(const pagmo::problem& problem, const pagmo::vector_double& dvs) const;
  std::string get_name() const { return "hormodular threads"; }
  template <class Archive>
  void serialize(Archive& ar, unsigned) {
    ar& workers;
  }
};

// Speeds in m/s of open-loop genotypes (by module index) over `evaluationTime`, simulated on
// `workers` threads with simulations from `pool`; the same numbers for any number of workers.
// When `stop` becomes true no further evaluation starts: those running finish, then it throws Error.
std::vector<double> evaluateGenotypes(SimulationPool& pool, const std::vector<Genotype>& genotypes,
                                      double evaluationTime, unsigned workers, const std::atomic<bool>* stop = nullptr);

}  // namespace hormodular

PAGMO_S11N_BFE_EXPORT_KEY(hormodular::ThreadEvaluator)
