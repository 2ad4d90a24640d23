// SPDX-License-Identifier: GPL-3.0-or-later
// Rules over MPI ranks (`evolve-rule --mpi`): rank 0 runs the loop and hands out one (rule, body)
// pair at a time to the worker ranks (dynamic scheduling, the largest bodies first); a worker builds
// the run's bodies from its options as rank 0 does (loadRuleBodies), walks the rule on the body with
// ruleSpeed() and sends the speed back, so a run over ranks is the run on threads, bit for bit.
#pragma once

#include "rules/rule_evolution.hpp"

namespace hormodular {

// For rank 0 of a run of `config`, with MPI started (mpiStart in evolve/mpi.hpp); with no worker
// rank it walks the bodies here, on `workers` threads.
RuleWalker mpiRuleWalker(const RuleEvolutionConfig& config, unsigned workers);
// The loop of ranks 1..K-1, until rank 0's mpiStop(); then it finalises MPI.
void runRuleMpiWorker();

}  // namespace hormodular
