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

namespace {

GaitModelRegistry& registry() {
  static GaitModelRegistry models("gait model",
                                  {std::make_shared<SinusoidGaitModel>(), std::make_shared<CpgGaitModel>(),
                                   std::make_shared<CpgFeedbackGaitModel>()});
  return models;
}

}  // namespace

const GaitModelRegistry& gaitModels() {
  return registry();
}

void registerGaitModel(GaitModelPtr model) {
  registry().add(std::move(model));
}

GaitModelPtr defaultGaitModel() {
  static const GaitModelPtr sinusoid = std::make_shared<SinusoidGaitModel>();
  return sinusoid;
}

}  // namespace hormodular
