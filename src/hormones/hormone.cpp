// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/hormone.hpp"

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
                               [](const HeadHormone&) { return std::string("head"); }},
                    hormone.payload);
}

std::string payloadText(const Hormone& hormone) {
  return std::visit(Overloaded{[](const PingHormone& p) { return p.senderOrientation.toString(); },
                               [](const LegHormone&) { return std::string(); },
                               [](const HeadHormone& h) {
                                 return "config=" + std::to_string(h.configurationId) +
                                        " discriminator=" + std::to_string(h.discriminator);
                               }},
                    hormone.payload);
}

}  // namespace hormodular
