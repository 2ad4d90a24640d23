// SPDX-License-Identifier: GPL-3.0-or-later
// Hormones: typed messages that travel only between bolted connectors (SPEC §5, thesis §6.3).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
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

// Tree protocol (any tree of modules): the canonical hash of the sender's side of the tree, seen
// from the connector it is sent through, and that side's height. Sent once the sender has heard
// this from every other used connector.
struct SubtreeHormone {
  std::uint64_t hash = 0;
  std::uint16_t height = 0;  // edges from the sender to the farthest module on its side
  bool operator==(const SubtreeHormone&) const = default;
};
// Tree protocol: sent from the tree's centre outwards: the configuration signature and the
// sender's key (the receiver derives its own key from it and the connection it came through).
struct TreeHeadHormone {
  std::uint64_t signature = 0;
  std::uint64_t senderKey = 0;  // < 2^48
  bool operator==(const TreeHeadHormone&) const = default;
};

using HormonePayload = std::variant<PingHormone, LegHormone, HeadHormone, SubtreeHormone, TreeHeadHormone>;

struct Hormone {
  Connector source = Connector::Front;  // the sender's connector
  HormonePayload payload;
  bool operator==(const Hormone&) const = default;
};

std::string typeName(const Hormone& hormone);     // "ping", "leg", "head", "subtree", "tree-head"
std::string payloadText(const Hormone& hormone);  // e.g. "0 90 0", "", "config=1 discriminator=2"
// The payload's size on a real module's bus (what a frame would carry after the type byte).
std::size_t payloadBytes(const Hormone& hormone);
inline constexpr std::size_t kMaxPayloadBytes = 16;  // one bus frame

// One connector: hormones received since the last processing, and hormones waiting to be sent.
struct Port {
  std::vector<Hormone> input;
  std::vector<Hormone> output;
};

// The four ports of one module, indexed by code(Connector). All a module controller can touch.
using ModulePorts = std::array<Port, kConnectorCount>;

}  // namespace hormodular
