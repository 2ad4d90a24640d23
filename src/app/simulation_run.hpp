// SPDX-License-Identifier: GPL-3.0-or-later
// One simulated run of a prepared controller and its report: what `simulate` prints and what the
// Python module returns, from the same code.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "app/run_setup.hpp"
#include "app/waypoints.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "hormodular/sim/scenario_run.hpp"

namespace hormodular::app {

struct Trajectory {
  std::vector<double> time;                      // s
  std::vector<std::array<double, 3>> centre;     // m, the robot's centre of mass
  std::vector<std::vector<double>> jointAngles;  // degrees, by module index
};

struct SimulationOutcome {
  RunResult result;
  long steps = 0;
  double wallSeconds = 0, cpuSeconds = 0;
  std::optional<Trajectory> trajectory;
  std::optional<ScenarioOutcome> scenario;   // when the run had a scenario: what each event did
  PhaseLocking phaseLocking;                 // coupled oscillators: sampled every communication period
  std::optional<WaypointTracker> waypoints;  // --waypoints: when the centre reached each
};

// Runs the prepared controller (and its scenario) in MuJoCo; samples the trajectory every
// `samplePeriod` s when given.
SimulationOutcome runSimulation(PreparedRun& run, std::optional<double> samplePeriod);

// What `simulate --json` prints.
nlohmann::ordered_json simulationJson(const PreparedRun& run, const SimulationOutcome& outcome);
// --emulate-modules: what every emulated module's firmware knows (from its status block), and the
// modules whose key or signature is not the C++ tree protocol's dry run's.
std::vector<EmulatedModuleStatus> emulatedStatuses(const PreparedRun& run);
// (Before the first event, with a scenario.)
std::vector<int> emulatedKeysDifferingFromCpp(const PreparedRun& run, const SimulationOutcome& outcome);
// The emulated MCUs' block of the report, from their statuses read once (emulatedStatuses(run)).
nlohmann::ordered_json emulatedModulesJson(const PreparedRun& run, const SimulationOutcome& outcome,
                                           const std::vector<EmulatedModuleStatus>& statuses);
// The configuration the run's modules found: the one the protocol gives the robot, when every
// module held it with a key at the end (before the first event, in a scenario run); nullopt when
// they did not (lost hormones, too short a run, an event before discovery completed).
std::optional<std::uint64_t> configurationFoundInRun(const PreparedRun& run, const SimulationOutcome& outcome);
// Why discovery did not complete in a run of a recognised robot (modules that cannot trust their
// IMU, hormones lost, too short a run); empty when it completed.
std::string incompleteDiscoveryMessage(const PreparedRun& run, const SimulationOutcome& outcome);

}  // namespace hormodular::app
