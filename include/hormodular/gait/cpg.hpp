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
#include "hormodular/topology/connector.hpp"

namespace hormodular {

// The coupling strength K, 1/s: its documented range (also the gene's bounds) and default.
NumberRule couplingRule();
inline constexpr double kDefaultCoupling = 10.0;

class CpgOscillator final : public Oscillator {
 public:
  CpgOscillator(OscillatorParams params, double frequencyHz, double coupling, std::optional<double> startPhase);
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
  std::array<std::optional<Heard>, kConnectorCount> heard_;
};

}  // namespace hormodular
