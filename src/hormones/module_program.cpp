// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/module_program.hpp"

#include "hormones/thesis_program.hpp"
#include "hormones/tree_program.hpp"

namespace hormodular {

std::string roleName(ModuleRole role) {
  switch (role) {
    case ModuleRole::Unknown:
      return "unknown";
    case ModuleRole::Head:
      return "head";
    case ModuleRole::Shoulder:
      return "shoulder";
    case ModuleRole::Limb:
      return "limb";
    case ModuleRole::Leg:
      return "leg";
  }
  return "unknown";
}

std::array<std::optional<PingLink>, kConnectorCount> readPingLinks(const ModulePorts& ports, const Orientation& own) {
  std::array<std::optional<PingLink>, kConnectorCount> links;
  for (Connector c : kAllConnectors)
    for (const Hormone& h : ports[code(c)].input) {
      const auto* ping = std::get_if<PingHormone>(&h.payload);
      if (!ping) continue;
      if (const auto rotation = relativeRotation(c, own, ping->senderOrientation))
        links[code(c)] = PingLink{h.source, *rotation, ping->senderOrientation};
    }
  return links;
}

LocalId localIdOf(const std::array<std::optional<PingLink>, kConnectorCount>& links) {
  ConnectorLinks ids;
  for (size_t i = 0; i < links.size(); ++i)
    if (links[i]) ids[i] = ConnectorLink{links[i]->remote, links[i]->rotation};
  return LocalId::fromLinks(ids);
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
    case Protocol::Thesis:
      return std::make_unique<ThesisProgram>(setup);
    case Protocol::Tree:
      return std::make_unique<TreeProgram>(setup);
  }
  return nullptr;
}

}  // namespace hormodular
