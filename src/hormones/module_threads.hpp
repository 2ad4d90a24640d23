// SPDX-License-Identifier: GPL-3.0-or-later
// The hormone controller's module threads (--threads): a thread per module program, meeting the
// controller at a barrier around each communication and each control step.
#pragma once

#include <atomic>
#include <barrier>
#include <exception>
#include <functional>
#include <thread>
#include <vector>

#include "hormodular/hormones/hormone_controller.hpp"

namespace hormodular {

// One thread per module program. The main thread hands out a job (communicate, or a joint target)
// and waits at the barrier until every module has done its own part.
class HormoneController::ModuleThreads {
 public:
  explicit ModuleThreads(size_t modules) : meet_(static_cast<std::ptrdiff_t>(modules) + 1) {
    for (size_t i = 0; i < modules; ++i)
      threads_.emplace_back([this, i] {
        for (;;) {
          meet_.arrive_and_wait();
          if (quit_.load()) return;
          job_(i);
          meet_.arrive_and_wait();
        }
      });
  }
  ~ModuleThreads() {
    quit_ = true;
    meet_.arrive_and_wait();
    for (auto& t : threads_) t.join();
  }
  void run(const std::function<void(size_t)>& job) {
    job_ = job;
    meet_.arrive_and_wait();
    meet_.arrive_and_wait();
  }

 private:
  std::barrier<> meet_;
  std::function<void(size_t)> job_;
  std::atomic<bool> quit_{false};
  std::vector<std::thread> threads_;
};

}  // namespace hormodular
