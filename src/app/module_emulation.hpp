// SPDX-License-Identifier: GPL-3.0-or-later
// `--emulate-modules`: the robot's modules as emulated ATmega2560s running the module firmware
// (include/hormodular/board/emulated_modules.hpp), wired as the robot is bolted, driving the joints.
#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "hormodular/board/emulated_modules.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/hormones/scenario_target.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular::app {

// Throws Error(`named`: this build has no simavr …) in a build without the emulated boards.
void requireModuleEmulation(const std::string& named);

// The emulator's wiring of a robot: its connections as links, its modules' orientations (from the
// IMU readings when given, else the file's), each module's drift drawn in ±driftPpm from `seed`.
EmulatedModulesSetup emulatedModulesSetup(const RobotDescription& robot, const std::filesystem::path& firmware,
                                          double driftPpm, std::uint64_t seed, bool defaultGait,
                                          std::span<const ImuReading> imu = {});

// The firmware ELF for a gait folder: built by `hormodular module-firmware` into `folder` (avr-gcc).
struct ModuleFirmwareBuild {
  std::shared_ptr<const TemporaryFolder> folder;  // where hex and elf are, when the build made it
  std::filesystem::path hex, elf;
  std::size_t flashBytes = 0, ramBytes = 0, tableBytes = 0, configurations = 0, entries = 0;
  std::size_t ruleBytes = 0;  // the rule's weights in flash
  int ruleHidden = 0;
};
ModuleFirmwareBuild buildModuleFirmware(const std::filesystem::path& gaits, const std::string& gaitModel,
                                        const std::filesystem::path& hex, const std::filesystem::path& elf);
// The same from gait tables already read (`gaits` names where they came from in messages), with
// `defaultRule` for the default gait (a `rule:FILE` model carries its own).
ModuleFirmwareBuild buildModuleFirmware(const GaitLibrary& library, const GaitModel& model,
                                        const std::filesystem::path& gaits, const std::filesystem::path& hex,
                                        const std::filesystem::path& elf,
                                        const ModuleRule& defaultRule = *shippedRule());
inline constexpr std::size_t kModuleFlashBytes = 262144;  // ATmega2560
inline constexpr std::size_t kModuleRamBytes = 8192;

// A robot controller of emulated modules: every control step runs every MCU to the step's time
// and reads the joint targets from their servo pulses.
class EmulatedModulesController final : public ScenarioTarget {
 public:
  // `firmware`: the build the setup's ELF belongs to (kept while the controller lives).
  EmulatedModulesController(RobotPtr robot, EmulatedModulesSetup setup,
                            std::shared_ptr<const ModuleFirmwareBuild> firmware = nullptr);
  const ModuleFirmwareBuild* firmware() const { return firmware_.get(); }
  void jointTargets(const ControlTick& tick, const RobotSensors& sensors, std::span<double> degrees) override;
  std::optional<double> ownCommunicationPeriod() const override { return EmulatedModules::kCommunicationPeriod; }
  // Scenario events: a detach cuts the link's wires, an attach wires the connectors (and writes the
  // turned part's orientation into its modules' EEPROM), a failure stops the module's MCU, a clock
  // event changes its resonator; a loss event is refused (the links are wires).
  void detach(int module, Connector c) override;
  void attach(int module, Connector c, int other, Connector otherConnector, int rotation) override;
  void fail(int module, FailureMode mode, double angleDeg) override;
  void setLinkLoss(int module, Connector c, double fraction) override;
  void setClockPpm(int module, double ppm, double now) override;
  std::vector<ModuleStatus> statuses() const override;
  bool failed(size_t module) const override { return frozen_.at(module).has_value() || limp_.at(module); }
  const Wiring& wiring() const override { return wiring_; }
  const EmulatedModules& emulator() const { return *emulator_; }
  double emulationWallSeconds() const { return wall_.count(); }

 private:
  RobotPtr robot_;
  EmulatedModulesSetup setup_;
  std::shared_ptr<const ModuleFirmwareBuild> firmware_;
  std::unique_ptr<EmulatedModules> emulator_;
  std::vector<double> last_;
  std::chrono::duration<double> wall_{0};
  Wiring wiring_;
  std::vector<EmulatedModulesSetup::Link> links_;  // every link wired so far, by the emulator's index
  std::vector<bool> connected_;
  std::vector<std::optional<double>> frozen_;  // a failed module whose joint holds this angle
  std::vector<bool> limp_;
};

}  // namespace hormodular::app
