// SPDX-License-Identifier: GPL-3.0-or-later
// A plugin that registers a gait model under a name hormodular has: refused at start-up.
#include "hormodular/gait/gait_model.hpp"
#include "hormodular/plugins.hpp"

namespace {

class AnotherCpg final : public hormodular::GaitModel {
 public:
  std::string name() const override { return "cpg"; }
  std::string help() const override { return "a second cpg"; }
  std::unique_ptr<hormodular::Oscillator> make(const hormodular::OscillatorParams& params, double frequencyHz,
                                               std::optional<double>) const override {
    return hormodular::SinusoidGaitModel().make(params, frequencyHz, std::nullopt);
  }
};

}  // namespace

HORMODULAR_PLUGIN() {
  hormodular::registerGaitModel(std::make_shared<AnotherCpg>());
}
