// SPDX-License-Identifier: GPL-3.0-or-later
// Wall-clock and CPU time of a piece of work and the process's peak memory, for reports only
// (never fed back into a run).
#pragma once

namespace hormodular::app {

class Stopwatch {
 public:
  Stopwatch();
  double wallSeconds() const;
  double cpuSeconds() const;

 private:
  double wallStart_;
  double cpuStart_;
};

// This process's peak resident memory (VmHWM), MiB; 0 when unknown.
double peakMemoryMiB();

}  // namespace hormodular::app
