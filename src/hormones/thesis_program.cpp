// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormones/thesis_program.hpp"

#include "hormodular/hormones/protocol.hpp"

namespace hormodular {

ThesisProgram::ThesisProgram(const ModuleProgramSetup& setup) : setup_(setup) {}

ModuleRole ThesisProgram::role() const {
  if (!localId_) return ModuleRole::Unknown;
  if (head_) return ModuleRole::Head;
  if (usedCount_ == 1) return ModuleRole::Leg;
  if (usedCount_ >= 3) return ModuleRole::Shoulder;
  return ModuleRole::Limb;
}

ModuleStatus ThesisProgram::status() const {
  ModuleStatus s;
  s.localId = localId_;
  s.role = role();
  if (configuration_) s.configuration = static_cast<std::uint64_t>(*configuration_);
  s.key = key_;
  s.discoveredStep = discoveredStep_;
  s.parameters = gait_.parameters();
  s.gait = gait_.origin();
  s.isHead = head_;
  s.orientationTrusted = imuTrusted_;
  s.unrecognisedLegCount = unrecognisedLegs_;
  return s;
}

void ThesisProgram::communicate(ModulePorts& ports, const ModuleClock& clock, const ModuleSensors& sensors) {
  imu_ = sensors.orientation;
  imuTrusted_ = sensors.orientationTrusted;
  readPings(ports, clock.step);
  handleLegs(ports);
  handleHead(ports);
  sendPings(ports);
  gait_.communicate(ports, clock, setup_.linkLatency);
  for (auto& port : ports) port.input.clear();
  setParameters(clock);
}

// A ping tells which connector it came in on, which connector sent it and the sender's
// orientation: the connector is used, and the mating rotation follows (docs/spec.md §3.3).
void ThesisProgram::readPings(const ModulePorts& ports, long step) {
  if (step < 1) return;  // the first pings are sent in step 0 and arrive for step 1
  const auto links = readPingLinks(ports, imu_);
  usedCount_ = 0;
  for (Connector c : kAllConnectors) {
    used_[code(c)] = links[code(c)].has_value();
    usedCount_ += used_[code(c)];
  }
  localId_ = localIdOf(links);
}

// Legs emit every step; others relay out of the connectors that heard none; the module that hears
// legs on every used connector (and is no leg itself) is the head and names the configuration
// from their number.
void ThesisProgram::handleLegs(ModulePorts& ports) {
  if (!localId_) return;
  std::array<bool, kConnectorCount> heard{};
  int heardCount = 0;
  for (Connector c : kAllConnectors) {
    for (const Hormone& h : ports[code(c)].input)
      if (std::holds_alternative<LegHormone>(h.payload)) heard[code(c)] = used_[code(c)];
    heardCount += heard[code(c)];
  }
  // A leg is never the head: in a two-module robot both modules are legs, as in the seed.
  head_ = usedCount_ >= 2 && heardCount == usedCount_;
  if (head_) {
    configuration_ = protocol::configurationForLegCount(heardCount);
    discriminator_.reset();
    if (configuration_)
      unrecognisedLegs_.reset();
    else
      unrecognisedLegs_ = heardCount;
  }
  if (usedCount_ == 1) {
    for (Connector c : kAllConnectors)
      if (used_[code(c)]) ports[code(c)].output.push_back({c, LegHormone{}});
  } else if (!head_ && heardCount > 0) {
    for (Connector c : kAllConnectors)
      if (used_[code(c)] && !heard[code(c)]) ports[code(c)].output.push_back({c, LegHormone{}});
  }
}

void ThesisProgram::handleHead(ModulePorts& ports) {
  if (!localId_) return;
  if (head_) {
    if (!configuration_) return;
    for (Connector c : kAllConnectors)
      if (used_[code(c)]) ports[code(c)].output.push_back({c, HeadHormone{*configuration_, code(c)}});
    return;
  }
  for (Connector in : kAllConnectors) {
    for (const Hormone& h : ports[code(in)].input) {
      const auto* head = std::get_if<HeadHormone>(&h.payload);
      if (!head) continue;
      configuration_ = head->configurationId;
      discriminator_ = head->discriminator;
      for (Connector out : kAllConnectors) {
        if (out == in || !used_[code(out)]) continue;
        const int discriminator =
            protocol::shoulderDiscriminator(head->configurationId, *localId_, out).value_or(head->discriminator);
        ports[code(out)].output.push_back({out, HeadHormone{head->configurationId, discriminator}});
      }
      return;  // one Head hormone per step is enough
    }
  }
}

void ThesisProgram::sendPings(ModulePorts& ports) const {
  for (Connector c : kAllConnectors) ports[code(c)].output.push_back({c, PingHormone{imu_}});
}

void ThesisProgram::setParameters(const ModuleClock& clock) {
  if (!localId_ || !configuration_) return;
  std::optional<GaitTable::Key> key;
  if (usedCount_ == 1) {
    if (discriminator_) key = protocol::legKey(*discriminator_);
  } else {
    key = localId_->value();
  }
  key_ = key;
  if (!key) return;
  const auto entry =
      setup_.gaits ? setup_.gaits->find(static_cast<GaitLibrary::Configuration>(*configuration_), *key) : std::nullopt;
  if (!entry) return;  // keep the last parameters (or keep still)
  gait_.set(*setup_.gaitModel, entry->params, entry->frequency, GaitOrigin::Table, clock);
  if (!discoveredStep_) discoveredStep_ = clock.step;
}

double ThesisProgram::control(const ModuleClock& clock, const ModuleSensors& sensors) {
  return gait_.control(clock, sensors);
}

}  // namespace hormodular
