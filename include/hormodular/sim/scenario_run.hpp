// SPDX-License-Identifier: GPL-3.0-or-later
// A run in which the robot changes while it walks (`simulate --scenario`): the events go to the
// physics (a detached part is a free body from that moment, an attached one is bolted where the
// event says, a failed joint goes limp or holds still) and to the hormone controller (the wiring,
// the failed module, the lossy link, the drifting clock); the modules notice only through their
// ports. Per event it measures when the modules noticed, when they settled again and how fast the
// robot walked before and after.
#pragma once

#include <optional>
#include <vector>

#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/robot/scenario.hpp"
#include "hormodular/sim/mjcf.hpp"
#include "hormodular/sim/mujoco_backend.hpp"

namespace hormodular {

// The switchable bolts a scenario needs: every connection it detaches or attaches, once.
std::vector<SwitchableBolt> scenarioBolts(const Scenario& scenario, const RobotDescription& robot);

struct EventReport {
  ScenarioEvent event;
  long step = 0;                               // the communication step the event happened in
  std::optional<long> noticedStep;             // the first step a module's local ID showed the change
  std::optional<long> rediscoveredStep;        // the last step before the next event (or the end) any module's
                                               // configuration, key or parameters changed
  int reportedModule = 0;                      // whose configuration `configuration` is
  std::optional<std::uint64_t> configuration;  // what that module found
  bool configurationHasGait = false;
  double speedBeforeCmS = 0;  // from the previous event (or the start) to this one
  double speedAfterCmS = 0;   // from the re-discovery (or the event) to the next event (or the end)
};

struct ScenarioOutcome {
  RunResult result;
  std::vector<EventReport> events;
  // What every module held just before the first event (at the end when there was none): what the
  // modules made of the robot as its file describes it.
  std::vector<ModuleStatus> beforeFirstEvent;
};

// Throws Error naming the event's line when an event would happen after the last control step of
// a run of `options` (at or after its end): it would never happen. `timeName` names the run time
// in the message ("--time").
void checkScenarioFitsRun(const Scenario& scenario, const RunOptions& options, double timestep,
                          const std::string& timeName);

// Runs `controller` on `simulation` (built with scenarioBolts()) for options.duration seconds with
// the scenario's events. Every event due at a control step is applied before that step; events
// after the last one never happen (the CLI refuses them up front: checkScenarioFitsRun). Throws
// Error naming the event's line when an attach would put its part inside the floor or the robot
// (MujocoSimulation::placeAndBolt).
ScenarioOutcome runScenario(MujocoSimulation& simulation, ScenarioTarget& controller, const Scenario& scenario,
                            const RunOptions& options, const GaitLibrary* gaits);

// Applies one event to a controller alone (no physics): dry runs and tests. `angleDeg` is the
// failing joint's angle.
void applyToController(ScenarioTarget& controller, const ScenarioEvent& event, double now, double angleDeg = 0);

}  // namespace hormodular
