// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/gait/oscillator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hormodular/gait/gait_model.hpp"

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

namespace hormodular {
namespace {

// cpg-feedback with both gains at 0 is cpg, bit for bit.
TEST(CpgFeedback, WithoutGainsItIsTheCpg) {
  const auto& models = gaitModels();
  const OscillatorParams plain{40, 5, 30, {8}}, zero{40, 5, 30, {8, 0, 0}};
  auto cpg = models.get("cpg")->make(plain, 1.0);
  auto feedback = models.get("cpg-feedback")->make(zero, 1.0);
  OscillatorSensors tilted;
  tilted.imuLive = true;
  tilted.gravity = {0, 0.5, -0.8660254037844386};
  tilted.jointAngleDeg = -30;
  for (int step = 0; step < 500; ++step) {
    feedback->sense(tilted);
    EXPECT_EQ(cpg->advance(step * 0.005), feedback->advance(step * 0.005)) << step;
  }
}

// The tilt reflex: a module turned 30° about its hinge leans its offset by TILT · 30° once the
// low-pass has settled; with no live IMU nothing changes.
TEST(CpgFeedback, TheTiltReflexShiftsTheOffsetByTheGainTimesTheTilt) {
  const auto& models = gaitModels();
  auto reflex = models.get("cpg-feedback")->make({0, 5, 0, {0, 0.5, 0}}, 1.0);
  auto blind = models.get("cpg-feedback")->make({0, 5, 0, {0, 0.5, 0}}, 1.0);
  OscillatorSensors tilted;
  tilted.imuLive = true;
  tilted.gravity = {0, std::sin(30 * std::numbers::pi / 180), -std::cos(30 * std::numbers::pi / 180)};
  OscillatorSensors noImu = tilted;
  noImu.imuLive = false;
  double angle = 0, still = 0;
  for (int step = 0; step <= 1000; ++step) {  // 5 s: ten time constants
    reflex->sense(tilted);
    blind->sense(noImu);
    angle = reflex->advance(step * 0.005);
    still = blind->advance(step * 0.005);
  }
  EXPECT_NEAR(angle, 5 + 0.5 * 30, 0.01);
  EXPECT_DOUBLE_EQ(still, 5);
}

// The lag feedback: a joint whose servo cannot keep up (60°/s where the gait asks 250°/s) lags
// behind every swing and slows its oscillator; one that follows exactly leaves it at the free rate.
TEST(CpgFeedback, AJointThatLagsBehindSlowsItsOscillator) {
  const auto& models = gaitModels();
  auto slow = models.get("cpg-feedback")->make({40, 0, 0, {0, 0, 5}}, 1.0);
  auto exact = models.get("cpg-feedback")->make({40, 0, 0, {0, 0, 5}}, 1.0);
  OscillatorSensors sensors;
  double slowJoint = 0, exactJoint = 0, previousSlow = 0, previousExact = 0;
  int slowCrossings = 0, exactCrossings = 0;
  for (int step = 0; step <= 2000; ++step) {  // 10 s at 1 Hz
    sensors.jointAngleDeg = slowJoint;
    slow->sense(sensors);
    const double s = slow->advance(step * 0.005);
    slowJoint += std::clamp(s - slowJoint, -0.3, 0.3);
    sensors.jointAngleDeg = exactJoint;
    exact->sense(sensors);
    const double e = exact->advance(step * 0.005);
    exactJoint = e;
    slowCrossings += previousSlow < 0 && s >= 0;
    exactCrossings += previousExact < 0 && e >= 0;
    previousSlow = s;
    previousExact = e;
  }
  EXPECT_EQ(exactCrossings, 9);  // upward zero crossings at 1, 2, …, 9 s
  EXPECT_LT(slowCrossings, exactCrossings);
  EXPECT_GT(slowCrossings, 0);  // slowed, never stopped or run backwards
}

TEST(CpgFeedback, ItsGainsAreGenesWithDocumentedBounds) {
  const auto columns = gaitModels().get("cpg-feedback")->extraColumns();
  ASSERT_EQ(columns.size(), 3u);
  EXPECT_EQ(columns[0].name, "K");
  EXPECT_EQ(columns[1].name, "TILT");
  EXPECT_EQ(columns[1].rule.low, -1);
  EXPECT_EQ(columns[1].rule.high, 1);
  EXPECT_EQ(columns[2].name, "LAG");
  EXPECT_EQ(columns[2].rule.low, 0);
  EXPECT_EQ(columns[2].rule.high, 10);
}

}  // namespace
}  // namespace hormodular
