// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/hormone_controller.hpp"

#include <algorithm>
#include <set>

#include "hormodular/hormones/protocol.hpp"

namespace hormodular {

HormoneController::HormoneController(RobotPtr robot, ModuleProgramSetup setup)
    : robot_(std::move(robot)), setup_(std::move(setup)) {
  for (int i = 0; i < robot_->moduleCount(); ++i) programs_.push_back(makeModuleProgram(setup_));
  ports_.resize(programs_.size());
}

// What module i's own sensors read. A run without IMU readings (the real robot: its boards have
// none) gives each module the orientation its robot file states.
ModuleSensors HormoneController::sensorsOf(size_t module, const RobotSensors& sensors) const {
  ModuleSensors s;
  if (module < sensors.jointAnglesDeg.size()) s.jointAngleDeg = sensors.jointAnglesDeg[module];
  if (module < sensors.imu.size()) {
    s.orientation = sensors.imu[module].orientation;
    s.orientationTrusted = sensors.imu[module].trusted;
  } else {
    s.orientation = robot_->module(static_cast<int>(module)).orientation;
  }
  return s;
}

void HormoneController::communicate(long step, const ControlTick& tick, const RobotSensors& sensors) {
  step_ = step;
  for (size_t i = 0; i < programs_.size(); ++i)
    programs_[i]->communicate(ports_[i], ModuleClock{step, tick.time, tick.dt}, sensorsOf(i, sensors));
  if (!localIdsKnown_ && std::all_of(programs_.begin(), programs_.end(),
                                     [](const auto& p) { return p->status().localId.has_value(); }))
    localIdsKnown_ = step;
  if (!allHaveParameters_) allHaveParameters_ = discoveryCompleteStep().has_value();
}

void HormoneController::jointTargets(const ControlTick& tick, const RobotSensors& sensors, std::span<double> degrees) {
  for (size_t i = 0; i < programs_.size(); ++i)
    degrees[i] = programs_[i]->jointTarget(ModuleClock{step_, tick.time, tick.dt}, sensorsOf(i, sensors));
  if (!parametersComplete_ && allHaveParameters_) parametersComplete_ = tick.time;
}

// Hormones leave through the output buffers and reach only the connector bolted to the sender's.
void HormoneController::deliver(long step) {
  for (const auto& module : robot_->modules()) {
    auto& ports = ports_[static_cast<size_t>(module.index)];
    for (Connector c : kAllConnectors) {
      auto& output = ports[code(c)].output;
      if (const auto& connection = module.at(c)) {
        auto& input = ports_[static_cast<size_t>(connection->module)][code(connection->remote)].input;
        for (const Hormone& h : output) {
          input.push_back(h);
          maxPayloadBytes_ = std::max(maxPayloadBytes_, payloadBytes(h));
          if (trace_) trace_({step, module.index, c, connection->module, connection->remote, h});
        }
      }
      output.clear();  // a free connector sends into the air
    }
  }
}

std::vector<ModuleStatus> HormoneController::statuses() const {
  std::vector<ModuleStatus> all;
  for (const auto& p : programs_) all.push_back(p->status());
  return all;
}

std::optional<long> HormoneController::discoveryCompleteStep() const {
  long last = -1;
  for (const auto& p : programs_) {
    const auto discovered = p->status().discoveredStep;
    if (!discovered) return std::nullopt;
    last = std::max(last, *discovered);
  }
  return last;
}

std::optional<long> HormoneController::discoverySteps() const {
  const auto complete = discoveryCompleteStep();
  if (!complete || !localIdsKnown_) return std::nullopt;
  return *complete - *localIdsKnown_;
}

ProtocolOutcome runProtocolDry(const RobotPtr& robot, const ModuleProgramSetup& setup) {
  HormoneController controller(robot, setup);
  ProtocolOutcome outcome;
  outcome.protocol = setup.protocol;
  outcome.keySteps.assign(controller.moduleCount(), std::nullopt);
  // Discovery needs at most 2·radius + 1 steps after the local IDs; a path of n modules has radius
  // n/2. Stop two steps after every module has its key (and its parameters, with gaits).
  const long limit = 2L * robot->moduleCount() + 20;
  long settledAt = -1;
  for (long k = 0; k < limit && (settledAt < 0 || k <= settledAt + 2); ++k) {
    controller.communicate(k, ControlTick{}, RobotSensors{});
    controller.deliver(k);
    bool settled = true;
    for (size_t i = 0; i < controller.moduleCount(); ++i) {
      const ModuleStatus s = controller.status(i);
      if (s.key && !outcome.keySteps[i]) outcome.keySteps[i] = k;
      settled = settled && s.key && (!setup.gaits || s.discoveredStep);
    }
    if (settled && settledAt < 0) settledAt = k;
  }
  outcome.modules = controller.statuses();
  outcome.maxPayloadBytes = controller.maxPayloadBytes();
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    const auto& m = outcome.modules[i];
    if (m.isHead && !outcome.headModule) {
      outcome.headModule = static_cast<int>(i);
      outcome.configuration = m.configuration;
      outcome.unrecognisedLegCount = m.unrecognisedLegCount;
    }
  }
  if (setup.gaits) {
    outcome.discoveryCompleteStep = controller.discoveryCompleteStep();
  } else if (std::all_of(outcome.keySteps.begin(), outcome.keySteps.end(), [](const auto& s) { return s.has_value(); })) {
    outcome.discoveryCompleteStep = **std::max_element(outcome.keySteps.begin(), outcome.keySteps.end());
  }
  if (outcome.discoveryCompleteStep && controller.localIdsKnownStep())
    outcome.discoverySteps = *outcome.discoveryCompleteStep - *controller.localIdsKnownStep();
  return outcome;
}

std::string configurationText(Protocol protocol, std::uint64_t configuration) {
  return protocol == Protocol::Thesis ? protocol::configurationName(static_cast<int>(configuration))
                                      : signatureText(configuration);
}

std::vector<GaitTable::Key> protocolKeys(const ProtocolOutcome& outcome, const RobotDescription& robot) {
  if (!outcome.configuration)
    throw Error({robot.sourceFile(), 0},
                outcome.protocol == Protocol::Thesis
                    ? "the thesis protocol does not recognise this robot (the head heard " +
                          std::to_string(outcome.unrecognisedLegCount.value_or(0)) +
                          " limbs; it knows 2, 3 and 4): use --protocol tree"
                    : "the tree protocol found no root for this robot");
  std::vector<GaitTable::Key> keys;
  std::map<GaitTable::Key, size_t> owner;
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    const auto& key = outcome.modules[i].key;
    if (!key) throw Error("module " + std::to_string(i) + " gets no gait-table key from the protocol");
    if (outcome.protocol == Protocol::Tree)
      if (const auto [it, inserted] = owner.emplace(*key, i); !inserted)
        throw Error("modules " + std::to_string(it->second) + " and " + std::to_string(i) + " got the same key " +
                    std::to_string(*key) + " (a hash collision: please report this robot)");
    keys.push_back(*key);
  }
  return keys;
}

void checkGaitLibraryCovers(const ProtocolOutcome& outcome, const GaitLibrary& gaits, const std::string& source) {
  if (!outcome.configuration) return;  // nothing to look up: the modules will hold still
  const auto config = *outcome.configuration;
  if (gaits.protocol != outcome.protocol)
    throw Error({source, 0}, "the gait folder is keyed for the " + protocolName(gaits.protocol) + " protocol, not the " +
                                 protocolName(outcome.protocol) + " protocol (--protocol " +
                                 protocolName(gaits.protocol) + ", or another --gaits)");
  const auto table = gaits.tables.find(config);
  if (table == gaits.tables.end()) {
    if (outcome.protocol == Protocol::Tree) return;
    throw Error({source, 0}, "no gait table for configuration " + std::to_string(config) + " (" +
                                 configurationText(outcome.protocol, config) + "): expected T" + std::to_string(config) +
                                 ".txt");
  }
  if (!gaits.frequencies.find(config))
    throw Error({source, 0}, "the frequency table has no row for configuration " + std::to_string(config) + " (" +
                                 configurationText(outcome.protocol, config) + ")");
  const auto file = gaits.tableSources.find(config);
  const std::string tableName =
      file != gaits.tableSources.end() ? file->second.filename().string() : "T" + std::to_string(config) + ".txt";
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    const auto& m = outcome.modules[i];
    if (m.key && !table->second.contains(*m.key))
      throw Error({source, 0}, "module " + std::to_string(i) + " (" + roleName(m.role) + ") will look up key " +
                                   std::to_string(*m.key) + ", which " + tableName + " lacks");
  }
}

}  // namespace hormodular
