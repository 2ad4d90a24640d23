// SPDX-License-Identifier: GPL-3.0-or-later
#include "app/stopwatch.hpp"

#include <ctime>
#include <fstream>
#include <string>

namespace hormodular::app {

namespace {
double now(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

Stopwatch::Stopwatch() : wallStart_(now(CLOCK_MONOTONIC)), cpuStart_(now(CLOCK_PROCESS_CPUTIME_ID)) {}
double Stopwatch::wallSeconds() const {
  return now(CLOCK_MONOTONIC) - wallStart_;
}
double Stopwatch::cpuSeconds() const {
  return now(CLOCK_PROCESS_CPUTIME_ID) - cpuStart_;
}

double peakMemoryMiB() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      double kib = 0;
      status >> kib;
      return kib / 1024.0;
    }
    status.ignore(1 << 12, '\n');
  }
  return 0;
}

}  // namespace hormodular::app
