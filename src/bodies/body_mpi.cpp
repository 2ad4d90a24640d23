// SPDX-License-Identifier: GPL-3.0-or-later
#include "bodies/body_mpi.hpp"

#include <chrono>
#include <string>
#include <thread>

#include "bodies/body_gait.hpp"
#include "hormodular/error.hpp"

#ifdef HORMODULAR_HAVE_MPI
#include <mpi.h>
#endif

namespace hormodular::bodies {

#ifdef HORMODULAR_HAVE_MPI

namespace {

// The tags of evolve/mpi.cpp: its mpiStop() ends this worker loop too.
constexpr int kWorkTag = 1, kResultTag = 2, kStopTag = 3;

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

RemoteEvaluator mpiBodyEvaluator() {
  return [](const std::vector<nlohmann::json>& tasks, const std::function<void(size_t, const nlohmann::json&)>& done) {
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (size < 2) {  // no worker ranks: evaluate here
      for (size_t i = 0; i < tasks.size(); ++i) done(i, evaluateBodyTask(tasks[i]));
      return;
    }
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
  };
}

void runBodyMpiWorker() {
  for (;;) {
    MPI_Status status;
    const std::string text = receiveText(0, MPI_ANY_TAG, status);
    if (status.MPI_TAG == kStopTag) break;
    nlohmann::json reply;
    try {
      const auto message = nlohmann::json::parse(text);
      reply = {{"index", message.at("index")}, {"result", evaluateBodyTask(message.at("task"))}};
    } catch (const std::exception& e) {
      reply = {{"index", nullptr}, {"error", e.what()}};
    }
    sendText(reply.dump(), 0, kResultTag);
  }
  MPI_Finalize();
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
