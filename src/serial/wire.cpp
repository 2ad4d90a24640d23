// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/serial/wire.hpp"

#include <algorithm>
#include <cmath>

#include "hormodular/error.hpp"
#include "hormodular/gait/oscillator.hpp"
#include "protocol.h"

namespace hormodular::wire {

static_assert(kServosPerBoard == HM_SERVOS);
static_assert(kBaud == static_cast<long>(HM_BAUD));
// A servo's 0..HM_ANGLE_MAX is the joint's -kJointLimitDeg..kJointLimitDeg, centred at HM_ANGLE_START.
static_assert(HM_ANGLE_START == kJointLimitDeg && HM_ANGLE_MAX == 2 * kJointLimitDeg,
              "the servo's range: protocol.h and oscillator.hpp disagree");

std::uint8_t servoAngle(double jointDegrees) {
  const double servo = std::round(std::clamp(jointDegrees, -kJointLimitDeg, kJointLimitDeg) + kJointLimitDeg);
  return static_cast<std::uint8_t>(servo);
}

std::vector<std::uint8_t> frame(std::span<const double> joints) {
  if (joints.size() > kMaxJoints)
    throw Error("the serial link drives at most " + std::to_string(kMaxJoints) +
                " joints (two boards), the robot has " + std::to_string(joints.size()));
  std::vector<std::uint8_t> bytes;
  auto board = [&](size_t first) {
    bytes.push_back(HM_CMD_SET_ALL);
    for (size_t j = first; j < first + kServosPerBoard; ++j)
      bytes.push_back(j < joints.size() ? servoAngle(joints[j]) : static_cast<std::uint8_t>(HM_ANGLE_START));
  };
  board(0);
  if (joints.size() > kServosPerBoard) {
    bytes.push_back(HM_CMD_RELAY);
    bytes.push_back(1 + kServosPerBoard);
    board(kServosPerBoard);
  }
  return bytes;
}

std::size_t frameBytes(int joints) {
  return joints > kServosPerBoard ? 2 * (1 + kServosPerBoard) + 2 : 1 + kServosPerBoard;
}

double frameSeconds(int joints) {
  return static_cast<double>(frameBytes(joints) * kBitsPerByte) / static_cast<double>(kBaud);
}

}  // namespace hormodular::wire
