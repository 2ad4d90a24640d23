// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/gait/gait_model.hpp"

#include "hormodular/error.hpp"
#include "hormodular/gait/cpg.hpp"

namespace hormodular {

std::unique_ptr<Oscillator> SinusoidGaitModel::make(const OscillatorParams& params, double frequencyHz,
                                                    std::optional<double>) const {
  return std::make_unique<SinusoidalOscillator>(params, frequencyHz);
}

std::vector<GaitColumn> CpgGaitModel::extraColumns() const {
  return {{"K", "coupling strength, 1/s", couplingRule(), kDefaultCoupling}};
}

std::unique_ptr<Oscillator> CpgGaitModel::make(const OscillatorParams& params, double frequencyHz,
                                               std::optional<double> startPhase) const {
  return std::make_unique<CpgOscillator>(params, frequencyHz, extraValue(*this, params, 0), startPhase);
}

std::vector<GaitColumn> CpgFeedbackGaitModel::extraColumns() const {
  auto columns = CpgGaitModel().extraColumns();
  columns.push_back({"TILT", "tilt reflex gain, degrees of offset per degree of tilt", tiltGainRule(), 0.0});
  columns.push_back({"LAG", "lag feedback gain, 1/s per rad of angle error", lagGainRule(), 0.0});
  return columns;
}

std::unique_ptr<Oscillator> CpgFeedbackGaitModel::make(const OscillatorParams& params, double frequencyHz,
                                                       std::optional<double> startPhase) const {
  const CpgFeedback feedback{extraValue(*this, params, 1), extraValue(*this, params, 2)};
  return std::make_unique<CpgOscillator>(params, frequencyHz, extraValue(*this, params, 0), startPhase, feedback);
}

std::string gaitTableColumnsText(const GaitModel& model) {
  std::string text = "ID A O Phi";
  for (const auto& column : model.extraColumns()) text += " " + column.name;
  return text;
}

double extraValue(const GaitModel& model, const OscillatorParams& params, size_t column) {
  if (column < params.extra.size()) return params.extra[column];
  return model.extraColumns().at(column).defaultValue;
}

GaitModels::GaitModels() {
  add(std::make_shared<SinusoidGaitModel>());
  add(std::make_shared<CpgGaitModel>());
  add(std::make_shared<CpgFeedbackGaitModel>());
}

void GaitModels::add(GaitModelPtr model) {
  if (!model) throw Error("a gait model cannot be null");
  const std::string name = model->name();
  models_[name] = std::move(model);
}

GaitModelPtr GaitModels::find(const std::string& name) const {
  if (const auto it = models_.find(name); it != models_.end()) return it->second;
  throw Error("unknown gait model \"" + name + "\" (known: " + namesText() + ")");
}

std::string GaitModels::namesText() const {
  std::string known;
  for (const auto& [n, m] : models_) known += (known.empty() ? "" : ", ") + n;
  return known;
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
