// SPDX-License-Identifier: GPL-3.0-or-later
// Hormones: typed messages that travel only between bolted connectors (SPEC §5, thesis §6.3).
#pragma once

#include <array>
#include <string>
#include <variant>
#include <vector>

#include "hormodular/topology/connector.hpp"
#include "hormodular/topology/orientation.hpp"

namespace hormodular {

// Every module sends one through every connector each communication step.
struct PingHormone {
  Orientation senderOrientation;  // what the sender's IMU reads
  bool operator==(const PingHormone&) const = default;
};
// Sent by legs (limb tips) every step and relayed towards the head.
struct LegHormone {
  bool operator==(const LegHormone&) const = default;
};
// Sent by the head back towards the legs: the configuration and which limb the hormone runs along.
struct HeadHormone {
  int configurationId = 0;
  int discriminator = 0;
  bool operator==(const HeadHormone&) const = default;
};

using HormonePayload = std::variant<PingHormone, LegHormone, HeadHormone>;

struct Hormone {
  Connector source = Connector::Front;  // the sender's connector
  HormonePayload payload;
  bool operator==(const Hormone&) const = default;
};

std::string typeName(const Hormone& hormone);     // "ping", "leg", "head"
std::string payloadText(const Hormone& hormone);  // e.g. "0 90 0", "", "config=1 discriminator=2"

// One connector: hormones received since the last processing, and hormones waiting to be sent.
struct Port {
  std::vector<Hormone> input;
  std::vector<Hormone> output;
};

// The four ports of one module, indexed by code(Connector). All a module controller can touch.
using ModulePorts = std::array<Port, kConnectorCount>;

}  // namespace hormodular
