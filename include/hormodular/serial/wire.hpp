// SPDX-License-Identifier: GPL-3.0-or-later
// The serial protocol's frames as the host builds them (docs/spec.md §8; byte values in firmware/common/protocol.h).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace hormodular::wire {

inline constexpr int kServosPerBoard = 8;
inline constexpr int kMaxJoints = 16;  // two boards
inline constexpr long kBaud = 57600;
inline constexpr int kBitsPerByte = 10;  // 8N1: start, 8 data, stop

// [-90, 90] degrees → [0, 180] servo degrees (adding 90, rounded, clamped).
std::uint8_t servoAngle(double jointDegrees);
// One update: 0x50 + the first 8 joints (padded with 90); with more than 8 joints also
// 0x52 9 0x50 + joints 8..15 for the second board.
std::vector<std::uint8_t> frame(std::span<const double> jointDegrees);
std::size_t frameBytes(int joints);
// Seconds the bytes of one frame take on the wire.
double frameSeconds(int joints);

}  // namespace hormodular::wire
