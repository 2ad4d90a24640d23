// SPDX-License-Identifier: GPL-3.0-or-later
// The wires between the modules' connectors, shared by both transports: what is bolted now, how
// lossy each link is, the one random stream every draw of a run comes from (the same seed gives the
// same clocks, losses and copies), the delivery trace, and the lock-step delivery itself.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/module_program.hpp"
#include "hormodular/portable_random.hpp"
#include "hormodular/topology/wiring.hpp"

namespace hormodular {

class HormoneLinks {
 public:
  HormoneLinks(const RobotDescription& robot, const TransportSettings& settings);

  const Wiring& wiring() const { return wiring_; }
  Wiring& wiring() { return wiring_; }
  const TransportSettings& settings() const { return settings_; }

  // The probability that a hormone sent from the connector is lost: the transport's and the link's.
  double lossOn(int module, Connector c) const;
  // Both ends of the link (when bolted) from now on.
  void setLinkLoss(int module, Connector c, double fraction);
  double drawUniform();  // [0, 1) from the seed

  void onDelivery(std::function<void(const DeliveredHormone&)> trace) { trace_ = std::move(trace); }
  void traced(const DeliveredHormone& delivered) const {
    if (trace_) trace_(delivered);
  }
  void notePayload(const Hormone& hormone);
  std::size_t maxPayloadBytes() const { return maxPayloadBytes_; }

  // Lock-step: every module's outputs reach only the connector bolted to the sender's (a failed
  // module hears nothing), arriving at `time`, in time for the next step; a free connector sends
  // into the air.
  void deliverLockStep(long step, double time, std::vector<ModulePorts>& ports,
                       const std::vector<std::optional<FailureMode>>& failure);

 private:
  Wiring wiring_;
  TransportSettings settings_;
  PortableRandom random_;
  std::vector<std::array<double, kConnectorCount>> linkLoss_;  // per module and connector
  std::function<void(const DeliveredHormone&)> trace_;
  std::size_t maxPayloadBytes_ = 0;
};

}  // namespace hormodular
