// SPDX-License-Identifier: GPL-3.0-or-later
#include "evolve/mpi.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <map>
#include <thread>
#include <vector>

#include "hormodular/evolve/evaluators.hpp"

#ifdef HORMODULAR_HAVE_MPI
#include <mpi.h>
#endif

namespace hormodular {

#ifdef HORMODULAR_HAVE_MPI

namespace {
constexpr int kWorkTag = 1, kResultTag = 2, kStopTag = 3;
}

bool mpiAvailable() {
  return true;
}

std::pair<int, int> mpiStart(int* argc, char*** argv) {
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return {rank, size};
}

void mpiStop() {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (rank == 0) {
    for (int w = 1; w < size; ++w) MPI_Send(nullptr, 0, MPI_DOUBLE, w, kStopTag, MPI_COMM_WORLD);
  } else {
    // A worker that stops with rank 0 takes rank 0's stop message first.
    for (;;) {
      MPI_Status status;
      MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
      int count = 0;
      MPI_Get_count(&status, MPI_DOUBLE, &count);
      std::vector<double> discarded(static_cast<size_t>(std::max(count, 1)));
      MPI_Recv(discarded.data(), count, MPI_DOUBLE, 0, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (status.MPI_TAG == kStopTag) break;
    }
  }
  MPI_Finalize();
}

void mpiAbort(int exitCode) {
  MPI_Abort(MPI_COMM_WORLD, exitCode);
}

pagmo::vector_double MpiEvaluator::operator()(const pagmo::problem& problem, const pagmo::vector_double& dvs) const {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const auto nx = problem.get_nx();
  const auto nobj = problem.get_nf();
  const size_t count = dvs.size() / nx;
  if (size < 2) return ThreadEvaluator{1, nullptr}(problem, dvs);  // no worker ranks: evaluate here
  pagmo::vector_double fitness(count * nobj);
  // [index, problem, x…]
  std::vector<double> message(nx + 2);
  message[1] = static_cast<double>(this->problem);
  size_t sent = 0, received = 0;
  auto sendTo = [&](int worker) {
    message[0] = static_cast<double>(sent);
    std::copy_n(dvs.begin() + static_cast<long>(sent * nx), nx, message.begin() + 2);
    MPI_Send(message.data(), static_cast<int>(nx + 2), MPI_DOUBLE, worker, kWorkTag, MPI_COMM_WORLD);
    ++sent;
  };
  for (int w = 1; w < size && sent < count; ++w) sendTo(w);
  while (received < count) {
    // Poll with a short sleep rather than block, so rank 0 does not eat a core.
    int ready = 0;
    MPI_Status status;
    while (!ready) {
      MPI_Iprobe(MPI_ANY_SOURCE, kResultTag, MPI_COMM_WORLD, &ready, &status);
      if (!ready) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    // [index, f…]
    std::vector<double> result(nobj + 1);
    MPI_Recv(result.data(), static_cast<int>(nobj + 1), MPI_DOUBLE, status.MPI_SOURCE, kResultTag, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    std::copy(result.begin() + 1, result.end(),
              fitness.begin() + static_cast<long>(result[0]) * static_cast<long>(nobj));
    ++received;
    if (sent < count) sendTo(status.MPI_SOURCE);
  }
  return fitness;
}

void runMpiWorker(const pagmo::problem& problem) {
  runMpiWorker([&](unsigned) { return problem; });
}

void runMpiWorker(const std::function<pagmo::problem(unsigned id)>& problemFor) {
  std::map<unsigned, pagmo::problem> problems;
  std::vector<double> message;
  for (;;) {
    MPI_Status status;
    MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
    int count = 0;
    MPI_Get_count(&status, MPI_DOUBLE, &count);
    message.resize(static_cast<size_t>(std::max(count, 1)));
    MPI_Recv(message.data(), count, MPI_DOUBLE, 0, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (status.MPI_TAG == kStopTag) break;
    const auto id = static_cast<unsigned>(message.at(1));
    auto found = problems.find(id);
    if (found == problems.end()) found = problems.emplace(id, problemFor(id)).first;
    const pagmo::vector_double x(message.begin() + 2, message.begin() + count);
    std::vector<double> result{message[0]};
    const auto f = found->second.fitness(x);
    result.insert(result.end(), f.begin(), f.end());
    MPI_Send(result.data(), static_cast<int>(result.size()), MPI_DOUBLE, 0, kResultTag, MPI_COMM_WORLD);
  }
  MPI_Finalize();
}

namespace {

void sendText(const std::string& text, int to, int tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

std::string receiveText(int from, int tag, MPI_Status& status) {
  MPI_Probe(from, tag, MPI_COMM_WORLD, &status);
  int count = 0;
  MPI_Get_count(&status, MPI_CHAR, &count);
  std::string text(static_cast<size_t>(std::max(count, 0)), '\0');
  MPI_Recv(text.data(), count, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return text;
}

}  // namespace

int mpiRankCount() {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

void mpiJsonTasks(const std::vector<nlohmann::json>& tasks,
                  const std::function<void(size_t, const nlohmann::json&)>& done) {
  const int size = mpiRankCount();
  if (size < 2) throw Error("no MPI worker ranks to send the tasks to");
  size_t sent = 0, received = 0;
  const auto sendTo = [&](int worker) {
    sendText(nlohmann::json{{"index", sent}, {"task", tasks[sent]}}.dump(), worker, kWorkTag);
    ++sent;
  };
  for (int w = 1; w < size && sent < tasks.size(); ++w) sendTo(w);
  while (received < tasks.size()) {
    int ready = 0;
    MPI_Status status;
    while (!ready) {  // polled, so that rank 0 does not eat a core
      MPI_Iprobe(MPI_ANY_SOURCE, kResultTag, MPI_COMM_WORLD, &ready, &status);
      if (!ready) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const auto message = nlohmann::json::parse(receiveText(status.MPI_SOURCE, kResultTag, status));
    ++received;
    if (sent < tasks.size()) sendTo(status.MPI_SOURCE);
    if (message.contains("error"))
      throw Error("MPI rank " + std::to_string(status.MPI_SOURCE) + ": " + message["error"].get<std::string>());
    done(message.at("index").get<size_t>(), message.at("result"));
  }
}

void runMpiJsonWorker(const std::function<nlohmann::json(const nlohmann::json&)>& work) {
  for (;;) {
    MPI_Status status;
    const std::string text = receiveText(0, MPI_ANY_TAG, status);
    if (status.MPI_TAG == kStopTag) break;
    nlohmann::json reply;
    try {
      const auto message = nlohmann::json::parse(text);
      reply = {{"index", message.at("index")}, {"result", work(message.at("task"))}};
    } catch (const std::exception& e) {
      reply = {{"index", nullptr}, {"error", e.what()}};
    }
    sendText(reply.dump(), 0, kResultTag);
  }
  MPI_Finalize();
}

#else

bool mpiAvailable() {
  return false;
}
std::pair<int, int> mpiStart(int*, char***) {
  throw Error("this build has no MPI (install libopenmpi-dev)");
}
void mpiStop() {}
void mpiAbort(int) {}
pagmo::vector_double MpiEvaluator::operator()(const pagmo::problem&, const pagmo::vector_double&) const {
  throw Error("this build has no MPI");
}
void runMpiWorker(const pagmo::problem&) {
  throw Error("this build has no MPI");
}
void runMpiWorker(const std::function<pagmo::problem(unsigned)>&) {
  throw Error("this build has no MPI");
}
int mpiRankCount() {
  return 1;
}
void mpiJsonTasks(const std::vector<nlohmann::json>&, const std::function<void(size_t, const nlohmann::json&)>&) {
  throw Error("this build has no MPI (install libopenmpi-dev)");
}
void runMpiJsonWorker(const std::function<nlohmann::json(const nlohmann::json&)>&) {
  throw Error("this build has no MPI (install libopenmpi-dev)");
}

#endif

}  // namespace hormodular

PAGMO_S11N_BFE_IMPLEMENT(hormodular::MpiEvaluator)
