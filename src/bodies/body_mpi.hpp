// SPDX-License-Identifier: GPL-3.0-or-later
// Bodies over MPI ranks (`evolve-body --mpi`): rank 0 runs the loop and hands one body's task to
// each worker rank at a time (dynamic scheduling); a worker learns the body's gait and sends the
// result back. The tasks and results are the threads' own (bodyTask, evaluateBodyTask), so a run
// over ranks gives the bodies, gaits and scores a run on threads gives.
#pragma once

#include "bodies/body_evolution.hpp"

namespace hormodular::bodies {

// For rank 0, with MPI started (mpiStart in evolve/mpi.hpp); with no worker rank it evaluates here.
RemoteEvaluator mpiBodyEvaluator();
// The loop of ranks 1..K-1, until rank 0's mpiStop(); then it finalises MPI.
void runBodyMpiWorker();

}  // namespace hormodular::bodies
