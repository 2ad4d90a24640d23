// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/module_program.hpp"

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

std::string gaitOriginName(GaitOrigin origin) {
  switch (origin) {
    case GaitOrigin::None:
      return "none";
    case GaitOrigin::Table:
      return "table";
    case GaitOrigin::Default:
      return "default";
    case GaitOrigin::Rule:
      return "rule";
  }
  return "none";
}

bool ModuleGait::set(const GaitModel& model, const OscillatorParams& params, double frequencyHz, GaitOrigin origin,
                     const ModuleClock& clock) {
  origin_ = origin;
  if (oscillator_ && params_ == params && frequency_ == frequencyHz) return false;
  const auto start = oscillator_ ? oscillator_->sharedPhase(clock.time) : std::nullopt;
  auto replacement = model.make(params, frequencyHz, start ? start : clock.startPhase);
  lastHeard_.fill(std::nullopt);  // the new oscillator has heard no one yet
  oscillator_ = std::move(replacement);
  params_ = params;
  frequency_ = frequencyHz;
  return true;
}

double ModuleGait::control(const ModuleClock& clock, const ModuleSensors& sensors) {
  if (!oscillator_) return 0.0;
  OscillatorSensors s;
  s.jointAngleDeg = sensors.jointAngleDeg;
  s.imuLive = sensors.imuLive;
  s.gravity = sensors.gravity;
  s.angularRateDegS = sensors.angularRateDegS;
  const Rotation r = sensors.orientation.rotation();  // module → world: gravity −z is −(row z) here
  s.restingGravity = {-static_cast<double>(r.m[2][0]), -static_cast<double>(r.m[2][1]),
                      -static_cast<double>(r.m[2][2])};
  oscillator_->sense(s);
  return oscillator_->advance(clock.time);
}

void ModuleGait::communicate(ModulePorts& ports, const ModuleClock& clock, double linkLatency) {
  if (!oscillator_) return;
  for (Connector c : kAllConnectors) {
    const int slot = code(c);
    for (const Hormone& h : ports[slot].input)
      if (const auto* phase = std::get_if<PhaseHormone>(&h.payload)) {
        oscillator_->hear(slot, phaseFromWire(phase->phase), h.arrivedAt - linkLatency);
        lastHeard_[slot] = clock.step;
      }
    if (lastHeard_[slot] && clock.step - *lastHeard_[slot] >= kLinkTimeoutSteps) {
      oscillator_->forget(slot);
      lastHeard_[slot].reset();
    }
  }
  if (const auto phase = oscillator_->sharedPhase(clock.time))
    for (Connector c : kAllConnectors) ports[code(c)].output.push_back({c, PhaseHormone{phaseToWire(*phase)}});
}

std::unique_ptr<ModuleProgram> makeModuleProgram(const ModuleProgramSetup& setup) {
  if (setup.program) return setup.program(setup);
  return setup.protocol.definition().makeProgram(setup);
}

}  // namespace hormodular
