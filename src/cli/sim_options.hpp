// SPDX-License-Identifier: GPL-3.0-or-later
// Options every subcommand that simulates shares: physics settings and run timing.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "hormodular/sim/settings.hpp"

namespace hormodular::cli {

struct SimulationCli {
  std::string physics = "default";
  std::optional<std::string> module;  // --module; the settings file's or "thesis" when not given
  std::string settingsFile;
  std::optional<double> timestep, friction, torqueLimit, speedLimit, positionGain, velocityGain, armature,
      contactTimeConstant;
  std::optional<int> solverIterations;

  void addTo(CLI::App* app);
  // The --physics preset, then the settings file, then --module, then the other flags. Throws Error for values out of
  // range.
  SimulationSettings resolve() const;
};

// Wall-clock and CPU time of a piece of work, for reporting only (never fed back into a run).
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

}  // namespace hormodular::cli
