// SPDX-License-Identifier: GPL-3.0-or-later
// Gait models: what turns one module's parameters (A, O, Φ and the robot's frequency) into an
// oscillator. Controllers hold oscillators only through the Oscillator interface and make them
// through a GaitModel, so a new gait model is one class plus one line in GaitModels' constructor
// (or one add() call by a user of the library).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hormodular/gait/oscillator.hpp"

namespace hormodular {

class GaitModel {
 public:
  virtual ~GaitModel() = default;
  virtual std::string name() const = 0;
  virtual std::unique_ptr<Oscillator> make(const OscillatorParams& params, double frequencyHz) const = 0;
};

// φ(t) = A · sin(2π f t + Φ) + O (SPEC §4): the thesis' model and the default.
class SinusoidGaitModel final : public GaitModel {
 public:
  std::string name() const override { return "sinusoid"; }
  std::unique_ptr<Oscillator> make(const OscillatorParams& params, double frequencyHz) const override;
};

using GaitModelPtr = std::shared_ptr<const GaitModel>;

// The gait models a run can choose by name. A value, not a global: each user holds its own.
class GaitModels {
 public:
  GaitModels();                                      // the built-in models
  void add(GaitModelPtr model);                      // replaces a model of the same name
  GaitModelPtr find(const std::string& name) const;  // throws Error naming the known models
  std::vector<std::string> names() const;

 private:
  std::map<std::string, GaitModelPtr> models_;
};

GaitModelPtr defaultGaitModel();  // the sinusoid

}  // namespace hormodular
