// SPDX-License-Identifier: GPL-3.0-or-later
// A plugin defined only in the tests (docs/architecture.md "Registries"): one file, one
// HORMODULAR_PLUGIN() registering a gait model of its own. tests/plugin/plugin_test.cpp and
// tests/python/test_plugin.py load it into the CLI, evolve (with resume) and Python, which know
// nothing of it.
#include <cmath>
#include <numbers>

#include "hormodular/gait/gait_model.hpp"
#include "hormodular/plugins.hpp"

namespace {

using namespace hormodular;

// φ(t) = O + A · tanh(S · sin(2πft + Φ)) / tanh(S): a sinusoid squared off by its sharpness S.
class SquareWave final : public Oscillator {
 public:
  SquareWave(const OscillatorParams& params, double frequencyHz, double sharpness)
      : params_(params), frequencyHz_(frequencyHz), sharpness_(sharpness) {}
  double advance(double t) override {
    const double wave = std::sin(2 * std::numbers::pi * frequencyHz_ * t + params_.phase * std::numbers::pi / 180);
    return clampJoint(params_.offset + params_.amplitude * std::tanh(sharpness_ * wave) / std::tanh(sharpness_));
  }
  std::unique_ptr<Oscillator> clone() const override { return std::make_unique<SquareWave>(*this); }

 private:
  OscillatorParams params_;
  double frequencyHz_, sharpness_;
};

class SquareWaveModel final : public GaitModel {
 public:
  std::string name() const override { return "square-wave"; }
  std::string help() const override { return "a sinusoid squared off by its sharpness S (a test plugin's)"; }
  std::vector<GaitColumn> extraColumns() const override {
    return {{"S", "sharpness", NumberRule::between(0.5, 10), 3.0}};
  }
  std::unique_ptr<Oscillator> make(const OscillatorParams& params, double frequencyHz,
                                   std::optional<double>) const override {
    return std::make_unique<SquareWave>(params, frequencyHz, extraValue(*this, params, 0));
  }
};

}  // namespace

HORMODULAR_PLUGIN() {
  registerGaitModel(std::make_shared<SquareWaveModel>());
}
