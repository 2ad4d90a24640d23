// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormones/hormone_links.hpp"

#include <algorithm>

namespace hormodular {

HormoneLinks::HormoneLinks(const RobotDescription& robot, const TransportSettings& settings)
    : wiring_(robot), settings_(settings), random_(settings.seed) {
  linkLoss_.assign(static_cast<std::size_t>(robot.moduleCount()), {0, 0, 0, 0});
}

double HormoneLinks::drawUniform() {
  return static_cast<double>(random_.next() >> 11) * 0x1.0p-53;
}

double HormoneLinks::lossOn(int module, Connector c) const {
  const double link = linkLoss_[static_cast<std::size_t>(module)][code(c)];
  return 1 - (1 - settings_.loss) * (1 - link);
}

void HormoneLinks::setLinkLoss(int module, Connector c, double fraction) {
  linkLoss_.at(static_cast<std::size_t>(module))[code(c)] = fraction;
  if (const auto& connection = wiring_.at(module, c))
    linkLoss_[static_cast<std::size_t>(connection->module)][code(connection->remote)] = fraction;
}

void HormoneLinks::notePayload(const Hormone& hormone) {
  maxPayloadBytes_ = std::max(maxPayloadBytes_, payloadBytes(hormone));
}

void HormoneLinks::deliverLockStep(long step, double time, std::vector<ModulePorts>& ports,
                                   const std::vector<std::optional<FailureMode>>& failure) {
  for (int index = 0; index < wiring_.moduleCount(); ++index) {
    for (Connector c : kAllConnectors) {
      auto& output = ports[static_cast<std::size_t>(index)][code(c)].output;
      if (const auto& connection = wiring_.at(index, c);
          connection && !failure[static_cast<std::size_t>(connection->module)]) {
        const double loss = lossOn(index, c);
        auto& input = ports[static_cast<std::size_t>(connection->module)][code(connection->remote)].input;
        for (const Hormone& h : output) {
          if (loss > 0 && drawUniform() < loss) continue;
          input.push_back(h);
          input.back().arrivedAt = time;
          notePayload(h);
          traced({step, index, c, connection->module, connection->remote, h});
        }
      }
      output.clear();
    }
  }
}

}  // namespace hormodular
