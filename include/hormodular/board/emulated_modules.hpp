// SPDX-License-Identifier: GPL-3.0-or-later
// One emulated microcontroller per module (libsimavr): every module runs the module firmware
// (firmware/module/, built by `hormodular module-firmware`) on its own ATmega2560 at 16 MHz times its
// resonator's error, and the robot's connections are wires between the UARTs of the connectors
// they join: a byte one module sends out of a connector reaches only the module bolted there.
// Everything runs in the caller's thread, in a fixed order, so a run is deterministic: advanceTo(t)
// runs every MCU, slice by slice, to its own cycle count for t.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "hormodular/error.hpp"

namespace hormodular {

struct EmulatedModulesSetup {
  std::filesystem::path firmware;  // the module firmware's ELF
  // Per module: its IMU at power-on in quarter turns (roll, pitch, yaw; 0..3), written to its EEPROM.
  std::vector<std::array<std::uint8_t, 3>> orientations;
  // Per module: its resonator's error, parts per million (+: fast).
  std::vector<double> driftPpm;
  // A connection: module a's connector ca wired to module b's connector cb (connectors 0..3).
  struct Link {
    int a, ca, b, cb;
  };
  std::vector<Link> links;
  bool defaultGait = true;  // false: a configuration without a table holds still (EEPROM byte 3)
};

// What a module's firmware knows, read from its status block in RAM (firmware/module/module.h).
struct EmulatedModuleStatus {
  std::optional<std::uint32_t> localId;
  bool root = false;
  std::optional<std::uint64_t> signature;
  std::optional<std::uint64_t> key;
  std::optional<long> discoveredStep;
  bool running = false;  // it runs a gait: these parameters
  double amplitude = 0, offset = 0, phaseDeg = 0, frequencyHz = 0;
  long step = -1;  // the last communication step it finished
  // Where its gait came from (module.h's HM_ORIGIN_*).
  static constexpr int kOriginNone = 0, kOriginTable = 1, kOriginDefault = 2, kOriginRule = 3;
  int origin = kOriginNone;
  // "none", "table", "default", "rule": as gaitOriginName() spells them
  const char* gaitName() const {
    return origin == kOriginTable     ? "table"
           : origin == kOriginDefault ? "default"
           : origin == kOriginRule    ? "rule"
                                      : "none";
  }
  int usedConnectors = 0;
  std::uint32_t framesDropped = 0, framesOverflow = 0, framesIgnored = 0;
  std::uint32_t busiestCommunicationCycles = 0, busiestControlCycles = 0;
  std::uint32_t busiestRuleCycles = 0;  // the longest evaluation of the rule (once per change of place)
  std::uint32_t ruleEvaluations = 0;
};

class EmulatedModules {
 public:
  static constexpr double kClockHz = 16e6;
  // The firmware's communication period, s: every fifth 20 ms servo frame (firmware/module/avr_main.c).
  static constexpr double kCommunicationPeriod = 0.1;
  // Throws Error for an unreadable or foreign ELF, a connector outside 0..3 or wired twice.
  explicit EmulatedModules(const EmulatedModulesSetup& setup);
  ~EmulatedModules();
  EmulatedModules(const EmulatedModules&) = delete;
  EmulatedModules& operator=(const EmulatedModules&) = delete;

  int modules() const;
  // Runs every MCU until its clock reads `seconds` (never backwards). Throws Error naming the
  // module when a firmware crashed, stopped, or made no communication step for a second.
  void advanceTo(double seconds);
  double time() const;
  // The joint angle the module's servo pulse asks for (degrees, -90..90), from the width Timer1
  // makes on OC1A; nullopt while the module sends no pulse.
  std::optional<double> jointTargetDeg(int module) const;
  EmulatedModuleStatus status(int module) const;
  // Cuts or restores the wires of link `index` (as given in the setup): a detach.
  void setLinkConnected(std::size_t index, bool connected);
  // Wires two connectors that were not wired in the setup (an attach); returns the link's index.
  std::size_t addLink(const EmulatedModulesSetup::Link& link);
  // The module's MCU stops (its firmware no longer runs: no bytes, no new pulse), for a failure.
  void halt(int module);
  // The module's resonator from now on, parts per million.
  void setDriftPpm(int module, double ppm);
  // What the module's IMU reads from now on (its EEPROM bytes 0..2, quarter turns).
  void setOrientation(int module, const std::array<std::uint8_t, 3>& quarterTurns);
  // Bytes on module's connector RX wire now, as if a neighbour (or noise) sent them: for tests of
  // garbage, corrupted and cut-off frames.
  void inject(int module, int connector, const std::vector<std::uint8_t>& bytes);
  std::uint64_t cycles(int module) const;  // CPU cycles it has run
  std::uint64_t bytesSent() const;         // over every link

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hormodular
