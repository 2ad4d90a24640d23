// SPDX-License-Identifier: GPL-3.0-or-later
// What every libsimavr user in the board package needs (the emulated boards, the emulated
// modules): simavr 1.6's quirks worked around once. Internal to the board package.
#pragma once

#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>

namespace hormodular {

// avr_terminate() (1.6) leaves the IRQ pool behind: this frees it (emulated_board.cpp).
void freeIrqs(avr_t* avr);

namespace emulation {
void noSleep(avr_t*, avr_cycle_count_t);  // replaces simavr's usleep() while the core sleeps
void installLogger();                     // simavr's errors and warnings to stderr, its chatter nowhere
void freeFirmware(elf_firmware_t& fw);    // what elf_read_firmware() allocated
}  // namespace emulation

}  // namespace hormodular
