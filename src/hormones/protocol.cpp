// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/protocol.hpp"

namespace hormodular::protocol {

std::optional<int> configurationForLegCount(int legs) {
  switch (legs) {
    case 2:
      return kMultiDof11;
    case 3:
      return kTripod;
    case 4:
      return kQuad;
    default:
      return std::nullopt;
  }
}

std::string configurationName(int configurationId) {
  switch (configurationId) {
    case kMultiDof11:
      return "MultiDof-11-2";
    case kTripod:
      return "MultiDof-7-tripod";
    case kQuad:
      return "MultiDof-9-quad";
    default:
      return "configuration " + std::to_string(configurationId);
  }
}

std::optional<int> shoulderDiscriminator(int configurationId, LocalId shoulder, Connector outgoing) {
  if (configurationId != kMultiDof11) return std::nullopt;
  if (outgoing != Connector::Right && outgoing != Connector::Left) return std::nullopt;
  const int side = outgoing == Connector::Right ? 0 : 1;
  if (shoulder.value() == 31466) return 2 + side;
  if (shoulder.value() == 70056) return 0 + side;
  return std::nullopt;
}

}  // namespace hormodular::protocol
