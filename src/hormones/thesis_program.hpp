// SPDX-License-Identifier: GPL-3.0-or-later
// The thesis' hormone protocol (docs/spec.md §5, thesis ch. 6) as a module program: pings, Leg hormones
// towards the head, Head hormones back; the head names the configuration from its leg count.
#pragma once

#include "hormodular/hormones/module_program.hpp"

namespace hormodular {

class ThesisProgram final : public ModuleProgram {
 public:
  explicit ThesisProgram(const ModuleProgramSetup& setup);

  void communicate(ModulePorts& ports, const ModuleClock& clock, const ModuleSensors& sensors) override;
  double control(const ModuleClock& clock, const ModuleSensors& sensors) override;
  ModuleStatus status() const override;
  std::optional<double> sharedPhase(double time) const override { return gait_.sharedPhase(time); }

 private:
  ModuleRole role() const;
  void readPings(const ModulePorts& ports, long step);
  void handleLegs(ModulePorts& ports);
  void handleHead(ModulePorts& ports);
  void sendPings(ModulePorts& ports) const;
  void setParameters(const ModuleClock& clock);

  ModuleProgramSetup setup_;
  Orientation imu_;
  bool imuTrusted_ = true;
  std::array<bool, kConnectorCount> used_{};
  int usedCount_ = 0;
  std::optional<LocalId> localId_;
  bool head_ = false;
  std::optional<int> configuration_;
  std::optional<int> discriminator_;
  std::optional<int> unrecognisedLegs_;
  std::optional<GaitTable::Key> key_;
  std::optional<long> discoveredStep_;
  ModuleGait gait_;
};

}  // namespace hormodular
