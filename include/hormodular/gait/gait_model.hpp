// SPDX-License-Identifier: GPL-3.0-or-later
// Gait models: what turns one module's parameters (A, O, Φ, the model's own columns and the
// robot's frequency) into an oscillator. Controllers hold oscillators only through the Oscillator
// interface and make them through a GaitModel, so a new gait model is one class plus one
// registerGaitModel() (a built-in: one line in gait_model.cpp's registry; a plugin: hormodular/plugins.hpp).
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/files.hpp"
#include "hormodular/gait/oscillator.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/registry.hpp"

namespace hormodular {

// A column a gait model adds after A O Φ in gait tables and genotype rows.
struct GaitColumn {
  std::string name;         // in table headers: "K"
  std::string description;  // "coupling strength, 1/s"
  NumberRule rule;          // the documented range; also the gene's bounds in evolution
  double defaultValue = 0;  // what a table without the column (a sinusoid table) runs with
};

class GaitModel {
 public:
  virtual ~GaitModel() = default;
  virtual std::string name() const = 0;
  virtual std::string help() const = 0;  // one line, for --help and docstrings
  virtual std::vector<GaitColumn> extraColumns() const { return {}; }
  // `startPhase` (radians): where a stateful oscillator starts (the phase of the one it replaces,
  // or a module's power-on state); nullopt: it follows the module's clock, as the sinusoid does.
  virtual std::unique_ptr<Oscillator> make(const OscillatorParams& params, double frequencyHz,
                                           std::optional<double> startPhase = std::nullopt) const = 0;
};

// φ(t) = A · sin(2π f t + Φ) + O (docs/spec.md §4): the thesis' model and the default.
class SinusoidGaitModel final : public GaitModel {
 public:
  std::string name() const override { return "sinusoid"; }
  std::string help() const override { return "the thesis' A·sin(2πft + Φ) + O, open loop (the default)"; }
  std::unique_ptr<Oscillator> make(const OscillatorParams& params, double frequencyHz,
                                   std::optional<double> startPhase) const override;
};

// Coupled phase oscillators (`cpg`, gait/cpg.hpp): the sinusoid's A O Φ plus a coupling strength K.
class CpgGaitModel final : public GaitModel {
 public:
  std::string name() const override { return "cpg"; }
  std::string help() const override { return "coupled phase oscillators: A O Φ plus a coupling strength K"; }
  std::vector<GaitColumn> extraColumns() const override;
  std::unique_ptr<Oscillator> make(const OscillatorParams& params, double frequencyHz,
                                   std::optional<double> startPhase) const override;
};

// Coupled oscillators with sensory feedback (`cpg-feedback`, CpgFeedback in gait/cpg.hpp): cpg's
// columns plus the tilt reflex's gain TILT and the lag feedback's gain LAG. With both at 0 it is cpg.
class CpgFeedbackGaitModel final : public GaitModel {
 public:
  std::string name() const override { return "cpg-feedback"; }
  std::string help() const override { return "cpg with sensory feedback: K plus tilt and lag gains TILT and LAG"; }
  std::vector<GaitColumn> extraColumns() const override;
  std::unique_ptr<Oscillator> make(const OscillatorParams& params, double frequencyHz,
                                   std::optional<double> startPhase) const override;
};

using GaitModelPtr = std::shared_ptr<const GaitModel>;

// The gait models a run can choose by name (--gait-model, gait-model.txt, run.json, Python's
// gait_model): the built-in ones and any registered. Registering refuses a name given twice.
using GaitModelRegistry = Registry<GaitModel>;
const GaitModelRegistry& gaitModels();
void registerGaitModel(GaitModelPtr model);

GaitModelPtr defaultGaitModel();  // the sinusoid
inline constexpr const char* kDefaultGaitModelName = "sinusoid";

// "ID A O Phi" followed by the model's columns ("ID A O Phi K").
std::string gaitTableColumnsText(const GaitModel& model);
// The value of the model's extra column `column` in `params`: the table's, else the model's default.
double extraValue(const GaitModel& model, const OscillatorParams& params, size_t column);

}  // namespace hormodular
