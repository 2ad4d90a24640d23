// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/gait/oscillator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hormodular/numbers.hpp"

namespace hormodular {

bool OscillatorParams::withinJointRange() const {
  return std::abs(offset) + amplitude <= kJointLimitDeg;
}

NumberRule amplitudeRule() {
  return NumberRule::between(0, 180, "°");
}
NumberRule offsetRule() {
  return NumberRule::between(-180, 180, "°");
}
NumberRule phaseRule() {
  return NumberRule::between(-3600, 3600, "°");
}
NumberRule frequencyRule() {
  return NumberRule::between(0, kMaxGaitFrequencyHz, " Hz");
}

void OscillatorParams::check(const SourceLocation& where, const std::string& who) const {
  checkNumber(amplitude, amplitudeRule(), where, who + ": amplitude A");
  checkNumber(offset, offsetRule(), where, who + ": offset O");
  checkNumber(phase, phaseRule(), where, who + ": phase Phi");
}

double clampJoint(double angleDeg) {
  return std::clamp(angleDeg, -kJointLimitDeg, kJointLimitDeg);
}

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
