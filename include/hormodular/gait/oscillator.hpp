// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/error.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular {

inline constexpr double kJointLimitDeg = 90.0;
// No servo of docs/spec.md §2 follows a faster gait; a larger frequency is a typo, not a gait.
inline constexpr double kMaxGaitFrequencyHz = 10.0;

// A, O, Φ of one oscillator, in degrees (docs/spec.md §4).
struct OscillatorParams {
  OscillatorParams() = default;
  OscillatorParams(double a, double o, double phi, std::vector<double> extraColumns = {})
      : amplitude(a), offset(o), phase(phi), extra(std::move(extraColumns)) {}
  double amplitude = 0;  // A >= 0
  double offset = 0;     // O
  double phase = 0;      // Φ
  // The gait model's own columns after A O Φ (GaitModel::extraColumns(), e.g. cpg's coupling K);
  // empty: the model's defaults.
  std::vector<double> extra;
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

// What a module senses, handed to its oscillator before every control step (feedback gait models).
struct OscillatorSensors {
  double jointAngleDeg = 0;                        // measured
  bool imuLive = false;                            // false: no IMU now (the real robot's boards); gravity holds still
  std::array<double, 3> gravity{0, 0, -1};         // measured, in the module's frame
  std::array<double, 3> restingGravity{0, 0, -1};  // where it points with the module as it lay at the start
  std::array<double, 3> angularRateDegS{0, 0, 0};
};

// What drives one joint: the angle (degrees, in [-90, 90]) at every control step. An oscillator may
// keep state (a phase it integrates); coupled ones (cpg) also share a phase with the oscillators of
// the neighbouring modules, which the module program carries in hormones.
class Oscillator {
 public:
  virtual ~Oscillator() = default;
  // The joint angle at `timeSeconds` (the module's own clock). Called once per control step with
  // times that never decrease; a stateful oscillator integrates up to that time.
  virtual double advance(double timeSeconds) = 0;
  virtual std::unique_ptr<Oscillator> clone() const = 0;
  // Coupled oscillators: the phase (radians) to share with the neighbours, as it is at
  // `timeSeconds`; nullopt for an oscillator that is not coupled.
  virtual std::optional<double> sharedPhase(double timeSeconds) const {
    (void)timeSeconds;
    return std::nullopt;
  }
  // What the neighbour on `slot` (a connector) shared: its phase as it was at `atTime` (this
  // module's clock), and that it stopped talking.
  virtual void hear(int slot, double phase, double atTime) {
    (void)slot;
    (void)phase;
    (void)atTime;
  }
  virtual void forget(int slot) { (void)slot; }
  // The module's sensors now, before advance(); oscillators without feedback ignore them.
  virtual void sense(const OscillatorSensors& sensors) { (void)sensors; }
};

// φ(t) = A · sin(2π f t + Φ) + O, clamped to ±90°.
class SinusoidalOscillator final : public Oscillator {
 public:
  SinusoidalOscillator(OscillatorParams params, double frequencyHz);
  double angleAt(double timeSeconds) const;
  double advance(double timeSeconds) override { return angleAt(timeSeconds); }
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
