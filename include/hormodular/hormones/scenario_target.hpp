// SPDX-License-Identifier: GPL-3.0-or-later
// What a scenario's events happen to (docs/hormones.md "Scenarios"): a robot controller whose
// wiring can change while it runs — the hormone controller, or the emulated modules
// (--emulate-modules). The scenario runner (sim/scenario_run.hpp) drives either through this.
#pragma once

#include <vector>

#include "hormodular/hormones/module_program.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/robot/scenario.hpp"
#include "hormodular/topology/wiring.hpp"

namespace hormodular {

class ScenarioTarget : public RobotController {
 public:
  // The events, from the next communication on.
  virtual void detach(int module, Connector c) = 0;
  virtual void attach(int module, Connector c, int other, Connector otherConnector, int rotation) = 0;
  // The module stops talking; with Freeze its joint holds `angleDeg`.
  virtual void fail(int module, FailureMode mode, double angleDeg) = 0;
  virtual void setLinkLoss(int module, Connector c, double fraction) = 0;
  // The module's clock from `now` on (throws Error where clocks cannot drift).
  virtual void setClockPpm(int module, double ppm, double now) = 0;
  // What every module knows now.
  virtual std::vector<ModuleStatus> statuses() const = 0;
  virtual bool failed(size_t module) const = 0;
  virtual const Wiring& wiring() const = 0;
};

}  // namespace hormodular
