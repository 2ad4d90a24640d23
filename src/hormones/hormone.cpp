// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/hormone.hpp"

#include <cmath>
#include <numbers>

#include "frame.h"
#include "hormodular/hormones/gait_library.hpp"

namespace hormodular {

// A hormone's payload fits one frame of the module firmware's links (frame.h), and the other way round.
static_assert(kMaxPayloadBytes == HM_FRAME_PAYLOAD_MAX, "the payload limit: hormone.hpp and frame.h disagree");

namespace {
template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;
}  // namespace

std::string typeName(const Hormone& hormone) {
  return std::visit(Overloaded{[](const PingHormone&) { return std::string("ping"); },
                               [](const LegHormone&) { return std::string("leg"); },
                               [](const HeadHormone&) { return std::string("head"); },
                               [](const SubtreeHormone&) { return std::string("subtree"); },
                               [](const TreeHeadHormone&) { return std::string("tree-head"); },
                               [](const PhaseHormone&) { return std::string("phase"); },
                               [](const CustomHormone& h) { return "custom-" + std::to_string(h.type); }},
                    hormone.payload);
}

std::string payloadText(const Hormone& hormone) {
  return std::visit(Overloaded{[](const PingHormone& p) { return p.senderOrientation.toString(); },
                               [](const LegHormone&) { return std::string(); },
                               [](const HeadHormone& h) {
                                 return "config=" + std::to_string(h.configurationId) +
                                        " discriminator=" + std::to_string(h.discriminator);
                               },
                               [](const SubtreeHormone& h) {
                                 return "hash=" + signatureText(h.hash) + " height=" + std::to_string(h.height);
                               },
                               [](const TreeHeadHormone& h) {
                                 return "signature=" + signatureText(h.signature) +
                                        " key=" + std::to_string(h.senderKey) +
                                        " default-phase=" + std::to_string(h.defaultPhase);
                               },
                               [](const PhaseHormone& h) { return "phase=" + std::to_string(h.phase); },
                               [](const CustomHormone& h) {
                                 static const char* hex = "0123456789abcdef";
                                 std::string text = "bytes=";
                                 for (size_t i = 0; i < h.size; ++i) {
                                   text += hex[h.bytes[i] >> 4];
                                   text += hex[h.bytes[i] & 15];
                                 }
                                 return text;
                               }},
                    hormone.payload);
}

// The tree protocol's hormones as their frames carry them (firmware/module/frame.h); Head:
// configuration and discriminator; Custom: its own bytes.
std::size_t payloadBytes(const Hormone& hormone) {
  return std::visit(Overloaded{[](const PingHormone&) -> std::size_t { return HM_FRAME_PING_BYTES; },
                               [](const LegHormone&) -> std::size_t { return 0; },
                               [](const HeadHormone&) -> std::size_t { return 2; },
                               [](const SubtreeHormone&) -> std::size_t { return HM_FRAME_SUBTREE_BYTES; },
                               [](const TreeHeadHormone&) -> std::size_t { return HM_FRAME_TREE_HEAD_BYTES; },
                               [](const PhaseHormone&) -> std::size_t { return HM_FRAME_PHASE_BYTES; },
                               [](const CustomHormone& h) -> std::size_t { return h.size; }},
                    hormone.payload);
}

std::uint16_t phaseToWire(double radians) {
  const double turns = radians / (2 * std::numbers::pi);
  const double fraction = turns - std::floor(turns);
  return static_cast<std::uint16_t>(static_cast<long>(std::lround(fraction * 65536.0)) & 0xffff);
}

double phaseFromWire(std::uint16_t turns) {
  return static_cast<double>(turns) * (2 * std::numbers::pi / 65536.0);
}

}  // namespace hormodular
