// SPDX-License-Identifier: GPL-3.0-or-later
// All module controllers of a robot, wired as the robot is bolted, run phase by phase in one
// thread (the seed's deterministic mode).
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "hormodular/hormones/module_controller.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

struct DeliveredHormone {
  long step = 0;
  int fromModule = 0;
  Connector fromConnector = Connector::Front;
  int toModule = 0;
  Connector toConnector = Connector::Front;
  Hormone hormone;
};

class HormoneController final : public RobotController {
 public:
  HormoneController(RobotPtr robot, std::shared_ptr<const GaitLibrary> gaits);

  void communicate(long step) override;
  void jointTargets(double t, std::span<double> degrees) override;
  void deliver(long step) override;

  const std::vector<ModuleController>& modules() const { return modules_; }
  // Called for every hormone that reaches a module.
  void onDelivery(std::function<void(const DeliveredHormone&)> trace) { trace_ = std::move(trace); }

  // The first step in which every module knows its local ID; the step in which the last module got
  // its parameters (nullopt while some module has none).
  std::optional<long> localIdsKnownStep() const { return localIdsKnown_; }
  std::optional<long> discoveryCompleteStep() const;
  std::optional<long> discoverySteps() const;
  // Measured from the run: the time (s, the clock the run gave jointTargets) of the first control
  // step in which every module drove its joint with its own parameters (nullopt until then).
  std::optional<double> parametersCompleteTime() const { return parametersComplete_; }

 private:
  RobotPtr robot_;  // the physical wiring, for delivering hormones; controllers never see it
  std::vector<ModuleController> modules_;
  std::vector<ModulePorts> ports_;
  std::function<void(const DeliveredHormone&)> trace_;
  std::optional<long> localIdsKnown_;
  std::optional<double> parametersComplete_;
};

// Runs the protocol alone (no physics) until it settles and returns each module's final state:
// what the protocol produces for this robot. Used to check the gait tables before a run and to key
// evolved gaits.
struct ProtocolOutcome {
  struct Module {
    std::optional<LocalId> localId;
    ModuleRole role = ModuleRole::Unknown;
    std::optional<int> configurationId;
    std::optional<GaitTable::Key> key;
  };
  std::vector<Module> modules;
  std::optional<int> configurationId;  // the one the head found
  std::optional<int> headModule;
  std::optional<int> unrecognisedLegCount;
};
ProtocolOutcome runProtocolDry(const RobotPtr& robot, int steps = 20);

// Throws Error naming the module and key when a key the protocol produces is missing.
void checkGaitLibraryCovers(const ProtocolOutcome& outcome, const GaitLibrary& gaits, const std::string& source);

}  // namespace hormodular
