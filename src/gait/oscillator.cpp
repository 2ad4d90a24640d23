// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/gait/oscillator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hormodular {

bool OscillatorParams::withinJointRange() const { return std::abs(offset) + amplitude <= kJointLimitDeg; }

double clampJoint(double angleDeg) { return std::clamp(angleDeg, -kJointLimitDeg, kJointLimitDeg); }

SinusoidalOscillator::SinusoidalOscillator(OscillatorParams params, double frequencyHz)
    : params_(params),
      frequency_(frequencyHz),
      phaseRad_(params.phase * std::numbers::pi / 180.0),
      omega_(2.0 * std::numbers::pi * frequencyHz) {}

double SinusoidalOscillator::angleAt(double t) const {
  return clampJoint(params_.amplitude * std::sin(omega_ * t + phaseRad_) + params_.offset);
}

std::unique_ptr<Oscillator> SinusoidalOscillator::clone() const {
  return std::make_unique<SinusoidalOscillator>(*this);
}

}  // namespace hormodular
