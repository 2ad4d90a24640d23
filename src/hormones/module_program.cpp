// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/module_program.hpp"

#include "hormones/thesis_program.hpp"
#include "hormones/tree_program.hpp"

namespace hormodular {

std::string roleName(ModuleRole role) {
  switch (role) {
    case ModuleRole::Unknown: return "unknown";
    case ModuleRole::Head: return "head";
    case ModuleRole::Shoulder: return "shoulder";
    case ModuleRole::Limb: return "limb";
    case ModuleRole::Leg: return "leg";
  }
  return "unknown";
}

bool ModuleGait::set(const GaitModel& model, const OscillatorParams& params, double frequencyHz) {
  if (oscillator_ && params_ == params && frequency_ == frequencyHz) return false;
  oscillator_ = model.make(params, frequencyHz);
  params_ = params;
  frequency_ = frequencyHz;
  return true;
}

std::unique_ptr<ModuleProgram> makeModuleProgram(const ModuleProgramSetup& setup) {
  if (setup.program) return setup.program(setup);
  switch (setup.protocol) {
    case Protocol::Thesis: return std::make_unique<ThesisProgram>(setup);
    case Protocol::Tree: return std::make_unique<TreeProgram>(setup);
  }
  return nullptr;
}

}  // namespace hormodular
