// SPDX-License-Identifier: GPL-3.0-or-later
// Evaluations over MPI ranks, for `hormodular evolve --mpi` (the CLI owns MPI's start and stop).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/problem.hpp>
#include <utility>

namespace hormodular {

// Rank 0 hands out one vector per message to the worker ranks (dynamic scheduling) and collects
// the results by index. Needs MPI initialised and runMpiWorker() running on ranks 1..K-1. A message
// names its problem by `problem` (a study's run); a lone `evolve` has problem 0.
struct MpiEvaluator {
  MpiEvaluator() = default;
  explicit MpiEvaluator(unsigned problemId) : problem(problemId) {}
  unsigned problem = 0;  // not part of a checkpoint: a resumed run gets its evaluator again
  pagmo::vector_double operator()(const pagmo::problem& problem, const pagmo::vector_double& dvs) const;
  std::string get_name() const { return "hormodular MPI"; }
  template <class Archive>
  void serialize(Archive&, unsigned) {}
};

bool mpiAvailable();
// MPI_Init_thread; returns this rank and the number of ranks.
std::pair<int, int> mpiStart(int* argc, char*** argv);
void mpiStop();  // tells the workers to stop (rank 0) or waits for that (workers), and finalises
// Stops every rank at once: for a worker whose error rank 0 cannot know about.
void mpiAbort(int exitCode);
// The loop of ranks 1..K-1: evaluate what rank 0 sends, until told to stop. `problemFor(id)` gives
// the problem a message names (made when first named, kept for the next).
void runMpiWorker(const pagmo::problem& problem);
void runMpiWorker(const std::function<pagmo::problem(unsigned id)>& problemFor);

// The number of ranks (1 without worker ranks); MPI must be started.
int mpiRankCount();
// JSON tasks over the worker ranks (evolve-body's bodies, evolve-rule's (rule, body) pairs): rank 0
// sends each task to the next free rank (dynamic scheduling, in the tasks' order) and hands every
// result to done(index, result) as it comes back; a worker's failure is an Error naming its rank.
// Needs worker ranks running runMpiJsonWorker().
void mpiJsonTasks(const std::vector<nlohmann::json>& tasks,
                  const std::function<void(size_t index, const nlohmann::json& result)>& done);
// The loop of ranks 1..K-1 for mpiJsonTasks: each task's result is work(task) (its exception goes
// back as the error), until rank 0's mpiStop(); then it finalises MPI.
void runMpiJsonWorker(const std::function<nlohmann::json(const nlohmann::json& task)>& work);

}  // namespace hormodular

PAGMO_S11N_BFE_EXPORT_KEY(hormodular::MpiEvaluator)
