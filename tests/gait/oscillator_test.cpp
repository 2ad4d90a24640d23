// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/gait/oscillator.hpp"

#include <gtest/gtest.h>

namespace hormodular {
namespace {

TEST(SinusoidalOscillator, FollowsTheFormula) {
  const SinusoidalOscillator osc({60, 10, 90}, 0.5);  // T = 2 s, phase 90°
  EXPECT_NEAR(osc.angleAt(0.0), 70.0, 1e-9);          // 60 sin(90°) + 10
  EXPECT_NEAR(osc.angleAt(0.5), 10.0, 1e-9);          // sin(180°) = 0
  EXPECT_NEAR(osc.angleAt(1.0), -50.0, 1e-9);
  EXPECT_NEAR(osc.angleAt(2.0), 70.0, 1e-9);  // one period later
}

TEST(SinusoidalOscillator, ClampsToTheServoRange) {
  const SinusoidalOscillator osc({80, 30, 90}, 1.0);  // peak would be 110°
  EXPECT_DOUBLE_EQ(osc.angleAt(0.0), 90.0);
  EXPECT_NEAR(osc.angleAt(0.5), -50.0, 1e-9);
  const SinusoidalOscillator low({80, -30, 270}, 1.0);
  EXPECT_DOUBLE_EQ(low.angleAt(0.0), -90.0);
}

TEST(SinusoidalOscillator, ZeroAmplitudeHoldsTheOffset) {
  const SinusoidalOscillator osc({0, -12.5, 45}, 1.3);
  for (double t = 0; t < 3; t += 0.1) EXPECT_DOUBLE_EQ(osc.angleAt(t), -12.5);
}

TEST(OscillatorParams, JointRange) {
  EXPECT_TRUE((OscillatorParams{60, 30, 0}.withinJointRange()));
  EXPECT_FALSE((OscillatorParams{60, -31, 0}.withinJointRange()));
}

}  // namespace
}  // namespace hormodular
