// SPDX-License-Identifier: GPL-3.0-or-later
// The module firmware as a module program (`--program firmware`): the host build of the C sources
// in firmware/module/, which avr-gcc builds for a module's own microcontroller. Every hormone goes
// into it and comes out of it as frame bytes (docs/spec.md §8.5), so the framing is exercised too.
// It speaks the tree protocol and runs the sinusoid and cpg gait models and the module rule (the
// default gait, and `rule:FILE` on the cpg oscillator); its keys, signatures, discovery steps and
// joint targets are the C++ TreeProgram's (tests/hormones/firmware_program_test.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "hormodular/hormones/module_program.hpp"

namespace hormodular {

// The program factory: every module runs its own copy of the firmware. Throws Error for a gait
// model the firmware does not run, naming the ones it does.
ModuleProgramFactory firmwareModuleProgram();
// The gait models the firmware runs: "sinusoid", "cpg", "rule:FILE".
bool firmwareRunsGaitModel(const std::string& model);
inline constexpr const char* kFirmwareGaitModelsText = "sinusoid, cpg or rule:FILE";

// The gait tables of `library` (a tree-protocol gait folder for `model`) and the rule the modules
// run (`model`'s under rule:FILE, which consults no table, else `defaultRule` for the default gait)
// as the C source the module firmware's flash holds (module_gaits.h): what `hormodular
// module-firmware` compiles in. Throws Error naming the folder for a thesis folder, a model the
// firmware does not run, or tables and rule larger than kFirmwareTableLimitBytes.
std::string firmwareGaitSource(const GaitLibrary& library, const GaitModel& model, const std::string& folder,
                               const ModuleRule& defaultRule = *shippedRule());
// The flash a rule's weights take in the firmware (floats).
std::size_t firmwareRuleBytes(const ModuleRule& rule);
// The flash the tables and the rule may take: __flash data is addressed with 16 bits (the low 64 KiB), less
// the interrupt vectors and start-up code the linker puts before it.
inline constexpr std::size_t kFirmwareTableLimitBytes = 65536 - 1024;
inline constexpr std::size_t kFirmwareEntryBytes = 24;          // key (8), A, O, Phi, K (4 each) on the AVR
inline constexpr std::size_t kFirmwareConfigurationBytes = 16;  // signature (8), f (4), first, count (2 each)

// What a module's firmware counted on its links (drop counters of the running program).
struct FirmwareFrameCounts {
  std::uint32_t dropped = 0;   // corrupt, or cut off mid-frame
  std::uint32_t overflow = 0;  // more frames than its inbox holds in one step
  std::uint32_t ignored = 0;   // whole frames of a type it does not use
};
// The counts of a program made by firmwareModuleProgram(); nullopt for any other program.
std::optional<FirmwareFrameCounts> firmwareFrameCounts(const ModuleProgram& program);

}  // namespace hormodular
