// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/serial/wire.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hormodular/error.hpp"
#include "hormodular/serial/serial_backend.hpp"

namespace hormodular {
namespace {

TEST(Wire, AnglesMapOntoTheServoRange) {
  EXPECT_EQ(wire::servoAngle(-90), 0);
  EXPECT_EQ(wire::servoAngle(0), 90);
  EXPECT_EQ(wire::servoAngle(90), 180);
  EXPECT_EQ(wire::servoAngle(12.4), 102);
  EXPECT_EQ(wire::servoAngle(12.6), 103);
  EXPECT_EQ(wire::servoAngle(-200), 0);
}

TEST(Wire, OneBoardFramePadsWith90) {
  const std::vector<double> tripod = {-90, -45, 0, 45, 90, 10, -10};
  EXPECT_EQ(wire::frame(tripod), (std::vector<std::uint8_t>{0x50, 0, 45, 90, 135, 180, 100, 80, 90}));
  EXPECT_EQ(wire::frameBytes(7), 9u);
}

TEST(Wire, TwoBoardsRelayJoints8To15) {
  std::vector<double> joints(11, 0.0);
  joints[8] = 30;
  joints[10] = -30;
  const auto f = wire::frame(joints);
  ASSERT_EQ(f.size(), 20u);
  EXPECT_EQ(f[9], 0x52);
  EXPECT_EQ(f[10], 9);
  EXPECT_EQ(f[11], 0x50);
  EXPECT_EQ(f[12], 120);
  EXPECT_EQ(f[13], 90);
  EXPECT_EQ(f[14], 60);
  EXPECT_EQ(f[15], 90);  // padding
  EXPECT_THROW(wire::frame(std::vector<double>(17, 0.0)), Error);
}

TEST(Wire, UpdatePeriodIsNeverShorterThanTheBytesTake) {
  bool increased = true;
  EXPECT_DOUBLE_EQ(chooseUpdatePeriod(0.002, 7, 0.1, &increased), 0.002);  // 9 bytes = 1.56 ms
  EXPECT_FALSE(increased);
  const double period = chooseUpdatePeriod(0.002, 11, 0.1, &increased);  // 20 bytes = 3.47 ms
  EXPECT_TRUE(increased);
  EXPECT_GE(period, wire::frameSeconds(11));
  EXPECT_NEAR(0.1 / period, std::round(0.1 / period), 1e-9);  // a whole number per t_comm
  EXPECT_DOUBLE_EQ(period, 0.1 / 28);
}

TEST(SerialPort, MissingDeviceIsAClearError) {
  try {
    SerialPort port("/dev/does-not-exist");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/does-not-exist: cannot open the serial port"), std::string::npos);
  }
}

}  // namespace
}  // namespace hormodular
