// SPDX-License-Identifier: GPL-3.0-or-later
// The one parallel loop of the evaluators (threads, evolve-rule's bodies): the same results for any
// number of workers, because every index's work is its own.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "hormodular/error.hpp"

namespace hormodular {

// Runs work(i) for i in [0, count) on up to `workers` threads, each taking the next index with its
// own worker from makeWorker(); rethrows the first failure.
template <class MakeWorker>
inline void forEachIndex(size_t count, unsigned workers, const MakeWorker& makeWorker,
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

}  // namespace hormodular
