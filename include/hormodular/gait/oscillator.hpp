// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <memory>
#include <string>

#include "hormodular/error.hpp"
#include "hormodular/files.hpp"

namespace hormodular {

inline constexpr double kJointLimitDeg = 90.0;
// No servo of SPEC §2 follows a faster gait; a larger frequency is a typo, not a gait.
inline constexpr double kMaxGaitFrequencyHz = 10.0;

// A, O, Φ of one oscillator, in degrees (SPEC §4).
struct OscillatorParams {
  double amplitude = 0;  // A >= 0
  double offset = 0;     // O
  double phase = 0;      // Φ
  bool operator==(const OscillatorParams&) const = default;
  // |O| + A <= 90: the joint never needs clamping.
  bool withinJointRange() const;
  // Throws Error(where, "<who>: …") for a value outside the documented ranges below.
  void check(const SourceLocation& where, const std::string& who) const;
};

// The documented ranges of gait numbers, in every file that holds them (genotypes, gait tables,
// frequency tables): A in [0, 180]°, O in [-180, 180]°, Φ in [-3600, 3600]°, f in [0, 10] Hz.
NumberRule amplitudeRule();
NumberRule offsetRule();
NumberRule phaseRule();
NumberRule frequencyRule();

// What drives one joint: the angle (degrees, in [-90, 90]) at a time.
class Oscillator {
 public:
  virtual ~Oscillator() = default;
  virtual double angleAt(double timeSeconds) const = 0;
  virtual std::unique_ptr<Oscillator> clone() const = 0;
};

// φ(t) = A · sin(2π f t + Φ) + O, clamped to ±90°.
class SinusoidalOscillator final : public Oscillator {
 public:
  SinusoidalOscillator(OscillatorParams params, double frequencyHz);
  double angleAt(double timeSeconds) const override;
  std::unique_ptr<Oscillator> clone() const override;
  const OscillatorParams& params() const { return params_; }
  double frequency() const { return frequency_; }

 private:
  OscillatorParams params_;
  double frequency_;
  double phaseRad_;
  double omega_;
};

double clampJoint(double angleDeg);

}  // namespace hormodular
