// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/gait/cpg.hpp"

#include <cmath>
#include <numbers>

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

CpgOscillator::CpgOscillator(OscillatorParams params, double frequencyHz, double coupling,
                             std::optional<double> startPhase)
    : params_(std::move(params)),
      omega_(kTurn * frequencyHz),
      phaseRad_(params_.phase * std::numbers::pi / 180.0),
      coupling_(coupling),
      startPhase_(startPhase) {}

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
    const double rate = omega_ + (heard ? coupling_ * pull / heard : 0.0);
    psi_ = wrapped(psi_ + rate * dt);
    time_ = t;
  }
  return clampJoint(params_.amplitude * std::sin(psi_ + phaseRad_) + params_.offset);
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
