// SPDX-License-Identifier: GPL-3.0-or-later
#include "bodies/body_mpi.hpp"

#include "bodies/body_gait.hpp"
#include "evolve/mpi.hpp"
#include "hormodular/error.hpp"

namespace hormodular::bodies {

#ifdef HORMODULAR_HAVE_MPI

RemoteEvaluator mpiBodyEvaluator() {
  return [](const std::vector<nlohmann::json>& tasks, const std::function<void(size_t, const nlohmann::json&)>& done) {
    if (mpiRankCount() < 2) {  // no worker ranks: evaluate here
      for (size_t i = 0; i < tasks.size(); ++i) done(i, evaluateBodyTask(tasks[i]));
      return;
    }
    mpiJsonTasks(tasks, done);
  };
}

void runBodyMpiWorker() {
  runMpiJsonWorker([](const nlohmann::json& task) { return evaluateBodyTask(task); });
}

#else

RemoteEvaluator mpiBodyEvaluator() {
  throw Error("this build has no MPI (install libopenmpi-dev)");
}
void runBodyMpiWorker() {
  throw Error("this build has no MPI (install libopenmpi-dev)");
}

#endif

}  // namespace hormodular::bodies
