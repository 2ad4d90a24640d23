// SPDX-License-Identifier: GPL-3.0-or-later
// The hormone transport and the module programs of a robot, run phase by phase in one thread (the
// seed's deterministic mode). The transport is generic: every module runs the same program, and
// hormones travel only between bolted connectors, one hop per communication step.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "hormodular/hormones/module_program.hpp"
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
  HormoneController(RobotPtr robot, ModuleProgramSetup setup);

  void communicate(long step, const ControlTick& tick, const RobotSensors& sensors) override;
  void jointTargets(const ControlTick& tick, const RobotSensors& sensors, std::span<double> degrees) override;
  void deliver(long step) override;

  Protocol protocol() const { return setup_.protocol; }
  size_t moduleCount() const { return programs_.size(); }
  ModuleStatus status(size_t module) const { return programs_.at(module)->status(); }
  std::vector<ModuleStatus> statuses() const;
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
  // The largest payload any delivered hormone carried, bytes.
  std::size_t maxPayloadBytes() const { return maxPayloadBytes_; }

 private:
  ModuleSensors sensorsOf(size_t module, const RobotSensors& sensors) const;

  RobotPtr robot_;  // the physical wiring, for delivering hormones; programs never see it
  ModuleProgramSetup setup_;
  std::vector<std::unique_ptr<ModuleProgram>> programs_;
  std::vector<ModulePorts> ports_;
  std::function<void(const DeliveredHormone&)> trace_;
  std::optional<long> localIdsKnown_;
  bool allHaveParameters_ = false;  // set after a communication step; parameters change only there
  std::optional<double> parametersComplete_;
  long step_ = 0;
  std::size_t maxPayloadBytes_ = 0;
};

// Runs the protocol alone (no physics) until every module has its key (or a step limit) and
// returns each module's final state: what the protocol produces for this robot. Used to check the
// gait tables before a run, to key evolved gaits and by `discover`.
struct ProtocolOutcome {
  Protocol protocol = Protocol::Thesis;
  std::vector<ModuleStatus> modules;
  std::vector<std::optional<long>> keySteps;   // the step each module first had its key
  std::optional<std::uint64_t> configuration;  // the one the head (root) found
  std::optional<int> headModule;
  std::optional<int> unrecognisedLegCount;     // thesis
  std::optional<long> discoverySteps;          // from all local IDs to the last key (or parameters, with gaits)
  std::optional<long> discoveryCompleteStep;
  std::size_t maxPayloadBytes = 0;
};
ProtocolOutcome runProtocolDry(const RobotPtr& robot, const ModuleProgramSetup& setup);

// The keys the protocol gives, by module index: throws Error when the protocol does not recognise
// the robot (thesis) or two modules got the same key (tree).
std::vector<GaitTable::Key> protocolKeys(const ProtocolOutcome& outcome, const RobotDescription& robot);

// Throws Error naming the module and key when a key the protocol produces is missing from a
// table the library has. A tree-protocol configuration with no table at all is not an error (the
// modules will hold still; see unknownConfigurationMessage()).
void checkGaitLibraryCovers(const ProtocolOutcome& outcome, const GaitLibrary& gaits, const std::string& source);

// The configuration as people read it: the thesis configuration's name, or the tree signature.
std::string configurationText(Protocol protocol, std::uint64_t configuration);

}  // namespace hormodular
