// SPDX-License-Identifier: GPL-3.0-or-later
// The `cpg` gait model: one phase oscillator per module, coupled to its bolted neighbours.
//
// Each module integrates a reduced phase ψ (the sinusoid's 2π f t) and drives its joint with
// A · sin(ψ + Φ) + O. Neighbours share ψ (the module program sends it in a hormone), and each
// module pulls its ψ towards theirs:
//
//     dψ_i/dt = 2π f + (K_i / n_i) · Σ_j wrap(ψ̂_j − ψ_i)
//
// over the n_i neighbours it hears, where ψ̂_j is neighbour j's last shared phase carried forward
// at 2π f from the moment it was shared and wrap() maps an angle into (−π, π]. Near lock this is
// Kuramoto's sin coupling; far from it, it pulls at full strength, so two modules that power up
// in antiphase do not linger at the unstable equilibrium sin(π) = 0. Locked, every ψ is equal, so the joints keep
// exactly the table's phase differences Φ_i − Φ_j: every sinusoid table runs as a CPG. Because what travels is ψ and
// not Φ, no module needs to know another's parameters. Dividing by n_i keeps a hub as stable as a leaf under the
// communication delay (K · t_comm well below 1 for K ≤ 20 /s at 0.1 s). On a tree of modules the in-step state is the
// only stable one (a tree has no loops to twist).
#pragma once

#include <array>
#include <optional>

#include "hormodular/gait/oscillator.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/topology/connector.hpp"

namespace hormodular {

// The coupling strength K, 1/s: its documented range (also the gene's bounds) and default.
NumberRule couplingRule();
inline constexpr double kDefaultCoupling = 10.0;

// Sensory feedback of the `cpg-feedback` model (docs/spec.md §4.2, docs/terrain.md "Sensory feedback"):
//  - a tilt reflex, offset modulation: O + TILT · θ, where θ is the module's tilt about its own hinge
//    axis away from how it lay at the start (IMU gravity, low-passed over kTiltTimeConstant so the
//    gait's own rocking averages out): on a slope the joints lean into it (the vestibular reflex of
//    Kimura et al.'s Tekken quadrupeds);
//  - a lag feedback, phase modulation: dψ/dt += LAG · e · cos(ψ + Φ), e the joint's angle error
//    (measured − commanded, rad): a joint held back by the ground slows its oscillator until it
//    follows, one ahead of it hurries it (Owaki et al.'s local "Tegotae" rule with the servo's
//    tracking error as its load sensor); the rate stays within [0, 2 · 2π f].
struct CpgFeedback {
  double tilt = 0;  // degrees of offset per degree of tilt
  double lag = 0;   // 1/s per rad of angle error
  bool any() const { return tilt != 0 || lag != 0; }
};
NumberRule tiltGainRule();                        // [-1, 1]
NumberRule lagGainRule();                         // [0, 10] /s
inline constexpr double kTiltTimeConstant = 0.5;  // s

class CpgOscillator final : public Oscillator {
 public:
  CpgOscillator(OscillatorParams params, double frequencyHz, double coupling, std::optional<double> startPhase,
                CpgFeedback feedback = {});
  void sense(const OscillatorSensors& sensors) override;
  double advance(double timeSeconds) override;
  std::unique_ptr<Oscillator> clone() const override;
  std::optional<double> sharedPhase(double timeSeconds) const override;
  void hear(int slot, double phase, double atTime) override;
  void forget(int slot) override;
  double coupling() const { return coupling_; }

 private:
  struct Heard {
    double phase = 0;  // radians
    double at = 0;     // s, this module's clock
  };
  OscillatorParams params_;
  double omega_, phaseRad_, coupling_;
  std::optional<double> startPhase_;
  bool started_ = false;
  double psi_ = 0;   // radians, in [0, 2π)
  double time_ = 0;  // the time psi_ is at
  CpgFeedback feedback_;
  std::optional<OscillatorSensors> sensed_;
  std::optional<double> commanded_;  // degrees, the last output
  double tiltDeg_ = 0;               // low-passed
  std::array<std::optional<Heard>, kConnectorCount> heard_;
};

}  // namespace hormodular
