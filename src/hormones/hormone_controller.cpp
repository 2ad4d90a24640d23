// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/hormone_controller.hpp"

#include <algorithm>

#include "hormodular/hormones/protocol.hpp"

namespace hormodular {

HormoneController::HormoneController(RobotPtr robot, std::shared_ptr<const GaitLibrary> gaits) : robot_(std::move(robot)) {
  for (const auto& m : robot_->modules()) modules_.emplace_back(m.orientation, gaits);
  ports_.resize(modules_.size());
}

void HormoneController::communicate(long step) {
  for (size_t i = 0; i < modules_.size(); ++i) modules_[i].communicate(ports_[i], step);
  if (!localIdsKnown_ &&
      std::all_of(modules_.begin(), modules_.end(), [](const ModuleController& m) { return m.localId().has_value(); }))
    localIdsKnown_ = step;
}

void HormoneController::jointTargets(double t, std::span<double> degrees) {
  for (size_t i = 0; i < modules_.size(); ++i) degrees[i] = modules_[i].jointAngle(t);
  if (!parametersComplete_ && discoveryCompleteStep()) parametersComplete_ = t;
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
          if (trace_) trace_({step, module.index, c, connection->module, connection->remote, h});
        }
      }
      output.clear();  // a free connector sends into the air
    }
  }
}

std::optional<long> HormoneController::discoveryCompleteStep() const {
  long last = -1;
  for (const auto& m : modules_) {
    if (!m.discoveredStep()) return std::nullopt;
    last = std::max(last, *m.discoveredStep());
  }
  return last;
}

std::optional<long> HormoneController::discoverySteps() const {
  const auto complete = discoveryCompleteStep();
  if (!complete || !localIdsKnown_) return std::nullopt;
  return *complete - *localIdsKnown_;
}

ProtocolOutcome runProtocolDry(const RobotPtr& robot, int steps) {
  HormoneController controller(robot, nullptr);
  for (long k = 0; k < steps; ++k) {
    controller.communicate(k);
    controller.deliver(k);
  }
  ProtocolOutcome outcome;
  for (size_t i = 0; i < controller.modules().size(); ++i) {
    const auto& m = controller.modules()[i];
    outcome.modules.push_back({m.localId(), m.role(), m.configurationId(), m.key()});
    if (m.isHead() && !outcome.headModule) {
      outcome.headModule = static_cast<int>(i);
      outcome.configurationId = m.configurationId();
      outcome.unrecognisedLegCount = m.unrecognisedLegCount();
    }
  }
  return outcome;
}

void checkGaitLibraryCovers(const ProtocolOutcome& outcome, const GaitLibrary& gaits, const std::string& source) {
  if (!outcome.configurationId) return;  // nothing to look up: the modules will hold still
  const int config = *outcome.configurationId;
  const auto table = gaits.tables.find(config);
  if (table == gaits.tables.end())
    throw Error({source, 0}, "no gait table for configuration " + std::to_string(config) + " (" +
                                 protocol::configurationName(config) + "): expected T" + std::to_string(config) + ".txt");
  if (!gaits.frequencies.find(config))
    throw Error({source, 0}, "the frequency table has no row for configuration " + std::to_string(config) + " (" +
                                 protocol::configurationName(config) + ")");
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    const auto& m = outcome.modules[i];
    if (m.key && !table->second.contains(*m.key))
      throw Error({source, 0}, "module " + std::to_string(i) + " (" + roleName(m.role) + ") will look up key " +
                                   std::to_string(*m.key) + ", which T" + std::to_string(config) + ".txt lacks");
  }
}

}  // namespace hormodular
