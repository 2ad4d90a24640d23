// SPDX-License-Identifier: GPL-3.0-or-later
// Batch evaluators: a batch of decision vectors in, their fitnesses out, in the same order
// whatever the number of workers — which is what keeps evolution reproducible.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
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

// One evaluation of a batch that may hold several robots (Python's evaluate(pairs=…)).
struct GaitCandidate {
  std::shared_ptr<SimulationPool> pool;  // its robot's simulations: candidates of one robot share them
  Genotype genotype;                     // by module index; run open loop when `keyed` is empty
  // Closed loop: the genotype keyed for the hormone controller of `robot`, run with the keyed gait's
  // model on the ideal transport, as evolve runs a candidate of a closed-loop gait model.
  std::optional<KeyedGait> keyed;
  RobotPtr robot;
};
// A candidate of a closed-loop `model`: `genotype` (by module index, with the model's columns) keyed
// by `protocol`'s keys of `robot`. Throws Error when the protocol does not recognise the robot, or
// when modules that share a key were given different parameters.
GaitCandidate keyedCandidate(std::shared_ptr<SimulationPool> pool, const RobotPtr& robot, const Genotype& genotype,
                             const GaitModelPtr& model, Protocol protocol);
// Speeds in m/s of `candidates` in their order, on `workers` threads; the same numbers for any
// number of workers. `stop` as for evaluateGenotypes.
std::vector<double> evaluateCandidates(const std::vector<GaitCandidate>& candidates, double evaluationTime,
                                       unsigned workers, const std::atomic<bool>* stop = nullptr);

}  // namespace hormodular

PAGMO_S11N_BFE_EXPORT_KEY(hormodular::ThreadEvaluator)
