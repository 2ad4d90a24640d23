// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/hormone.hpp"

#include "hormodular/hormones/gait_library.hpp"

namespace hormodular {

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
                               [](const TreeHeadHormone&) { return std::string("tree-head"); }},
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
                                        " key=" + std::to_string(h.senderKey);
                               }},
                    hormone.payload);
}

// Ping: three angles as quarter-turn codes (1 byte each); Head: configuration and discriminator;
// Subtree: 8-byte hash + 2-byte height; TreeHead: 8-byte signature + 6-byte key.
std::size_t payloadBytes(const Hormone& hormone) {
  return std::visit(Overloaded{[](const PingHormone&) -> std::size_t { return 3; },
                               [](const LegHormone&) -> std::size_t { return 0; },
                               [](const HeadHormone&) -> std::size_t { return 2; },
                               [](const SubtreeHormone&) -> std::size_t { return 10; },
                               [](const TreeHeadHormone&) -> std::size_t { return 14; }},
                    hormone.payload);
}

}  // namespace hormodular
