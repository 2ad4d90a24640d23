// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/gait/gait_model.hpp"

#include "hormodular/error.hpp"

namespace hormodular {

std::unique_ptr<Oscillator> SinusoidGaitModel::make(const OscillatorParams& params, double frequencyHz) const {
  return std::make_unique<SinusoidalOscillator>(params, frequencyHz);
}

GaitModels::GaitModels() {
  add(std::make_shared<SinusoidGaitModel>());
}

void GaitModels::add(GaitModelPtr model) {
  if (!model) throw Error("a gait model cannot be null");
  const std::string name = model->name();
  models_[name] = std::move(model);
}

GaitModelPtr GaitModels::find(const std::string& name) const {
  if (const auto it = models_.find(name); it != models_.end()) return it->second;
  std::string known;
  for (const auto& [n, m] : models_) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown gait model \"" + name + "\" (known: " + known + ")");
}

std::vector<std::string> GaitModels::names() const {
  std::vector<std::string> names;
  for (const auto& [n, m] : models_) names.push_back(n);
  return names;
}

GaitModelPtr defaultGaitModel() {
  static const GaitModelPtr sinusoid = std::make_shared<SinusoidGaitModel>();
  return sinusoid;
}

}  // namespace hormodular
