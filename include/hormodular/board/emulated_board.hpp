// SPDX-License-Identifier: GPL-3.0-or-later
// The control board(s) emulated on libsimavr: the real AVR firmware (ATmega328P, 16 MHz) behind a
// pseudo-terminal that a host opens like the board's serial port. One board, or a master and the
// second board on the master's I2C bus (address 2).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hormodular/error.hpp"

namespace hormodular {

struct BoardOptions {
  bool realtime = true;  // pace simulated time to the wall clock; false: as fast as possible
  // Wall-clock delay between a host opening the pty and the boards leaving reset, so that a host
  // that flushes the port right after opening it does not lose the "Ok!" banner.
  int bootDelayMs = 10;
};

// The boards are held in reset until a host opens the pty; then they boot. When the host closes
// it they are held again, and the next open resets them (as the Arduino's DTR auto-reset does), so
// every session starts with "Ok!". Bytes the host writes before the firmware enables its UART wait.
// The UART runs at the firmware's baud rate (a byte takes ~0.17 ms of simulated time), the two
// boards' clocks stay within ~10 us of each other, and their I2C bus stretches the clock as the
// real TWI does. All of libsimavr runs in one thread of this object; the methods are thread-safe.
class EmulatedBoards {
 public:
  // elfs: {master} or {master, slave}. Throws Error with a clear message on failure.
  explicit EmulatedBoards(const std::vector<std::string>& elfs, BoardOptions options = {});
  ~EmulatedBoards();  // stops the thread, closes the pty, frees simavr
  EmulatedBoards(const EmulatedBoards&) = delete;
  EmulatedBoards& operator=(const EmulatedBoards&) = delete;

  const std::string& ptyPath() const;  // e.g. /dev/pts/5: what a host opens like a serial port
  int boards() const;

  // Last measured pulse width (microseconds, from the pin's rising and falling edges timed in AVR
  // cycles) of each servo channel of board `board` (0 master, 1 slave); 0 until a full pulse was seen.
  std::array<double, 8> pulseWidthsUs(int board) const;
  bool led(int board) const;  // pin 13 (PB5) level
  // What happened on the boards since the last call (a firmware that crashed or stopped, the
  // emulation stopping on an error); the emulator never prints.
  Diagnostics takeNotes();
  double simulatedSeconds() const;  // master's simulated time since construction
  uint64_t bytesReceived() const;   // bytes the master's UART has taken from the host
  // Blocks until the master's clock passes `seconds` (also while no host has the pty open: the
  // clock stands still then). Returns early only when the master can never run again: unplugged,
  // or its firmware crashed or stopped.
  void waitForSimulatedTime(double seconds) const;
  // Blocks until the master's UART has taken `count` bytes from the host in all. False when that did
  // not happen within `timeout` (wall clock) or the master can never run again.
  bool waitForBytesReceived(uint64_t count, std::chrono::milliseconds timeout) const;
  // Blocks until the master can never run again (unplugged, its firmware crashed or stopped). False
  // when that did not happen within `timeout`.
  bool waitUntilStopped(std::chrono::milliseconds timeout) const;
  // Blocks until the boards are held in reset because no host has the pty open (after
  // construction, or after the host closed it). False when that did not happen within `timeout`.
  bool waitUntilHeldForHost(std::chrono::milliseconds timeout) const;
  // Closes the pty's master end: the host sees the cable pulled (EIO / POLLHUP). The boards stop.
  void unplug();

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace hormodular
