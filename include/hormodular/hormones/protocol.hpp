// SPDX-License-Identifier: GPL-3.0-or-later
// The constants of the thesis' hormone protocol (docs/spec.md §5), in one place.
#pragma once

#include <optional>
#include <string>

#include "hormodular/topology/local_id.hpp"

namespace hormodular::protocol {

inline constexpr int kMultiDof11 = 0;
inline constexpr int kTripod = 1;
inline constexpr int kQuad = 2;

// The head names the configuration by the number of limbs it hears Leg hormones from.
std::optional<int> configurationForLegCount(int legs);
std::string configurationName(int configurationId);  // "MultiDof-7-tripod", …

// A leg's gait-table key: 17^4 + discriminator.
inline constexpr std::uint32_t kLegKeyBase = kLocalIdCount;
constexpr std::uint32_t legKey(int discriminator) {
  return kLegKeyBase + static_cast<std::uint32_t>(discriminator);
}

// In MultiDof-11-2 the two shoulders fill in the discriminator of the Head hormones they relay to
// their side limbs: 2/3 (right/left) for the shoulder whose ID is 31466, 0/1 for 70056 — the order
// of the seed's vectorToTable.m and its MultiDof-11-2 gait table (docs/spec.md §5).
// nullopt: relay the discriminator unchanged.
std::optional<int> shoulderDiscriminator(int configurationId, LocalId shoulder, Connector outgoing);

}  // namespace hormodular::protocol
