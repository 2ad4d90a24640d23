// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/gait/cpg.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hormodular/numbers.hpp"

namespace hormodular {

namespace {
constexpr double kTurn = 2 * std::numbers::pi;
constexpr double kBlend = 0.3;
constexpr double kBlendWindowRad = 12 * std::numbers::pi / 180;

double wrapped(double phase) {
  const double w = std::fmod(phase, kTurn);
  return w < 0 ? w + kTurn : w;
}
}  // namespace

NumberRule couplingRule() {
  return NumberRule::between(0, 20, " /s");
}
NumberRule tiltGainRule() {
  return NumberRule::between(-1, 1);
}
NumberRule lagGainRule() {
  return NumberRule::between(0, 10, " /s");
}

namespace {
// The module's rotation about its hinge axis (x) from `resting` to `now`, degrees.
double tiltAboutHingeDeg(const std::array<double, 3>& resting, const std::array<double, 3>& now) {
  const double cross = resting[1] * now[2] - resting[2] * now[1];
  const double dot = resting[1] * now[1] + resting[2] * now[2];
  return std::atan2(cross, dot) * 180.0 / std::numbers::pi;
}
}  // namespace

CpgOscillator::CpgOscillator(OscillatorParams params, double frequencyHz, double coupling,
                             std::optional<double> startPhase, CpgFeedback feedback)
    : params_(std::move(params)),
      omega_(kTurn * frequencyHz),
      phaseRad_(params_.phase * std::numbers::pi / 180.0),
      coupling_(coupling),
      startPhase_(startPhase),
      feedback_(feedback) {}

void CpgOscillator::sense(const OscillatorSensors& sensors) {
  if (feedback_.any()) sensed_ = sensors;
}

double CpgOscillator::advance(double t) {
  if (!started_) {
    psi_ = wrapped(startPhase_ ? *startPhase_ : omega_ * t);
    time_ = t;
    started_ = true;
  } else if (const double dt = t - time_; dt > 0) {
    double pull = 0;
    int heard = 0;
    for (const auto& h : heard_)
      if (h) {
        pull += std::remainder(h->phase + omega_ * (time_ - h->at) - psi_, kTurn);
        ++heard;
      }
    double rate = omega_ + (heard ? coupling_ * pull / heard : 0.0);
    if (sensed_ && feedback_.lag != 0 && commanded_) {
      const double error = (sensed_->jointAngleDeg - *commanded_) * std::numbers::pi / 180.0;
      rate = std::clamp(rate + feedback_.lag * error * std::cos(psi_ + phaseRad_), 0.0, 2 * omega_);
    }
    if (sensed_ && feedback_.tilt != 0 && sensed_->imuLive) {
      const double tilt = tiltAboutHingeDeg(sensed_->restingGravity, sensed_->gravity);
      tiltDeg_ += (tilt - tiltDeg_) * std::min(1.0, dt / kTiltTimeConstant);
    }
    psi_ = wrapped(psi_ + rate * dt);
    time_ = t;
  }
  if (!feedback_.any()) return clampJoint(params_.amplitude * std::sin(psi_ + phaseRad_) + params_.offset);
  const double offset = params_.offset + feedback_.tilt * tiltDeg_;
  commanded_ = clampJoint(params_.amplitude * std::sin(psi_ + phaseRad_) + offset);
  return *commanded_;
}

std::unique_ptr<Oscillator> CpgOscillator::clone() const {
  return std::make_unique<CpgOscillator>(*this);
}

std::optional<double> CpgOscillator::sharedPhase(double t) const {
  if (!started_) return std::nullopt;
  return wrapped(psi_ + omega_ * (t - time_));
}

// A neighbour's phase carried forward is exact but for its own coupling, which changes it slowly;
// what varies from one hormone to the next is the link's latency jitter. So a hormone close to
// the estimate moves it part of the way (a low-pass on the jitter), and one far from it (the first,
// or after a neighbour restarted) replaces it.
void CpgOscillator::hear(int slot, double phase, double atTime) {
  auto& heard = heard_.at(static_cast<size_t>(slot));
  if (heard) {
    const double predicted = heard->phase + omega_ * (atTime - heard->at);
    const double surprise = std::remainder(phase - predicted, kTurn);
    if (std::abs(surprise) < kBlendWindowRad) {
      heard = Heard{wrapped(predicted + kBlend * surprise), atTime};
      return;
    }
  }
  heard = Heard{wrapped(phase), atTime};
}

void CpgOscillator::forget(int slot) {
  heard_.at(static_cast<size_t>(slot)).reset();
}

}  // namespace hormodular
