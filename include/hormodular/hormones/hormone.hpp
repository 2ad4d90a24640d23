// SPDX-License-Identifier: GPL-3.0-or-later
// Hormones: typed messages that travel only between bolted connectors (docs/spec.md §5, thesis §6.3).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "hormodular/topology/connector.hpp"
#include "hormodular/topology/orientation.hpp"

namespace hormodular {

inline constexpr std::size_t kMaxPayloadBytes = 16;  // one bus frame after its type byte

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
// Tree protocol: sent from the tree's centre outwards: the configuration signature, the
// sender's key (the receiver derives its own key from it and the connection it came through) and
// the sender's phase in the default gait (the receiver derives its own likewise).
struct TreeHeadHormone {
  std::uint64_t signature = 0;
  std::uint64_t senderKey = 0;     // < 2^48
  std::uint16_t defaultPhase = 0;  // 1/65536 turns
  bool operator==(const TreeHeadHormone&) const = default;
};
// Coupled oscillators (gait model cpg): the sender's oscillator phase ψ when it was sent.
struct PhaseHormone {
  std::uint16_t phase = 0;  // 1/65536 turns
  bool operator==(const PhaseHormone&) const = default;
};
// A message of a module program's own (a protocol or controller outside the core): a type of
// its choosing and up to kMaxPayloadBytes bytes, e.g. a small struct:
//   ports[c].output.push_back({c, CustomHormone::of(kMyType, MyMessage{…})});
//   if (auto m = std::get<CustomHormone>(h.payload).as<MyMessage>(kMyType)) …
struct CustomHormone {
  std::uint8_t type = 0;
  std::uint8_t size = 0;
  std::array<std::uint8_t, kMaxPayloadBytes> bytes{};

  template <class T>
  static CustomHormone of(std::uint8_t type, const T& value) {
    static_assert(std::is_trivially_copyable_v<T>, "a hormone carries plain bytes");
    static_assert(sizeof(T) <= kMaxPayloadBytes, "a hormone's payload is at most 16 bytes");
    CustomHormone h;
    h.type = type;
    h.size = static_cast<std::uint8_t>(sizeof(T));
    std::memcpy(h.bytes.data(), &value, sizeof(T));
    return h;
  }
  // The payload as a T when it has this type and T's size; nullopt otherwise.
  template <class T>
  std::optional<T> as(std::uint8_t wanted) const {
    static_assert(std::is_trivially_copyable_v<T> && sizeof(T) <= kMaxPayloadBytes);
    if (type != wanted || size != sizeof(T)) return std::nullopt;
    T value;
    std::memcpy(&value, bytes.data(), sizeof(T));
    return value;
  }
  bool operator==(const CustomHormone&) const = default;
};

using HormonePayload =
    std::variant<PingHormone, LegHormone, HeadHormone, SubtreeHormone, TreeHeadHormone, PhaseHormone, CustomHormone>;

struct Hormone {
  Connector source = Connector::Front;  // the sender's connector
  HormonePayload payload;
  // The receiver's clock (s) when the hormone arrived: a module's UART stamps every frame it
  // receives, so a program knows how long a hormone waited for it. Set by the transport; not part
  // of what a hormone says (equality ignores it).
  double arrivedAt = 0;
  bool operator==(const Hormone& other) const { return source == other.source && payload == other.payload; }
};

std::string typeName(const Hormone& hormone);     // "ping", "leg", "head", "subtree", "tree-head"
std::string payloadText(const Hormone& hormone);  // e.g. "0 90 0", "", "config=1 discriminator=2"
// The payload's size on a real module's bus (what a frame would carry after the type byte).
std::size_t payloadBytes(const Hormone& hormone);

// Phases in 1/65536 turns, as PhaseHormone and TreeHeadHormone carry them, and back (radians).
std::uint16_t phaseToWire(double radians);
double phaseFromWire(std::uint16_t turns);

// One connector: hormones received since the last processing, and hormones waiting to be sent.
struct Port {
  std::vector<Hormone> input;
  std::vector<Hormone> output;
};

// The four ports of one module, indexed by code(Connector). All a module controller can touch.
using ModulePorts = std::array<Port, kConnectorCount>;

}  // namespace hormodular
