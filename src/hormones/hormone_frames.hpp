// SPDX-License-Identifier: GPL-3.0-or-later
// Hormones as the module firmware's link frames (firmware/module/frame.h, docs/spec.md §8.5), both
// ways: the one place that knows which payload bytes a hormone has on a module's wire.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "frame.h"
#include "hormodular/hormones/hormone.hpp"

namespace hormodular {

// The frame bytes of a tree-protocol hormone (ping, subtree, tree-head, phase) sent out of its
// source connector; empty for the other hormones, which no module firmware sends.
std::vector<std::uint8_t> encodeHormoneFrame(const Hormone& hormone);
// A whole, checked frame as a hormone; nullopt for a type or size the firmware does not use.
std::optional<Hormone> decodeHormoneFrame(const hm_frame& frame);

// Quarter turns 0..3 of an orientation's angles, and back.
std::uint8_t quarterTurnCode(int degrees);
Orientation orientationFromCodes(std::uint8_t roll, std::uint8_t pitch, std::uint8_t yaw);

}  // namespace hormodular
