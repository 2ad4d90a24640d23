// SPDX-License-Identifier: GPL-3.0-or-later
// The module controller: one class, identical in every module (SPEC §5, thesis ch. 6).
//
// By construction it sees only its own four ports, its own orientation (the IMU it would have)
// and its clock (the communication step and time it is given), plus the gait tables it carries.
// It cannot see the robot description or any other module: this header does not even declare
// them (tests/hormones/isolation_test.cpp fails to compile if that changes).
#pragma once

#include <memory>
#include <optional>

#include "hormodular/gait/oscillator.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/hormones/hormone.hpp"
#include "hormodular/topology/local_id.hpp"

namespace hormodular {

enum class ModuleRole { Unknown, Head, Shoulder, Limb, Leg };
std::string roleName(ModuleRole role);

class ModuleController {
 public:
  ModuleController(Orientation imu, std::shared_ptr<const GaitLibrary> gaits);

  // Once per communication step: read and clear the input buffers, work out the local ID, role
  // and configuration, put the hormones to send in the output buffers, and set the oscillator.
  void communicate(ModulePorts& ports, long step);
  // Every control step: the joint angle in degrees (0 — holding still — until parameters are known).
  double jointAngle(double timeSeconds) const;

  // What the module knows, for reports.
  std::optional<LocalId> localId() const { return localId_; }
  ModuleRole role() const;
  std::optional<int> configurationId() const { return configuration_; }
  std::optional<GaitTable::Key> key() const { return key_; }
  std::optional<long> discoveredStep() const { return discoveredStep_; }
  // For a head that could not name the configuration: how many limbs it heard.
  std::optional<int> unrecognisedLegCount() const { return unrecognisedLegs_; }
  bool isHead() const { return head_; }

 private:
  void readPings(const ModulePorts& ports, long step);
  void handleLegs(ModulePorts& ports);
  void handleHead(ModulePorts& ports);
  void sendPings(ModulePorts& ports) const;
  void setParameters(long step);

  Orientation imu_;
  std::shared_ptr<const GaitLibrary> gaits_;
  std::array<bool, kConnectorCount> used_{};
  int usedCount_ = 0;
  std::optional<LocalId> localId_;
  bool head_ = false;
  std::optional<int> configuration_;
  std::optional<int> discriminator_;
  std::optional<int> unrecognisedLegs_;
  std::optional<GaitTable::Key> key_;
  std::optional<long> discoveredStep_;
  std::optional<SinusoidalOscillator> oscillator_;
};

}  // namespace hormodular
