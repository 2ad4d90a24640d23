// SPDX-License-Identifier: GPL-3.0-or-later
// The emulated boards' shared state (emulated_board.cpp): the constants of the ATmega328P and of the
// emulation, one board, and EmulatedBoards::Impl, whose methods live in three files — the lifecycle
// (emulated_board.cpp), the simulation loop with the pty and UART bridge (board_host.cpp) and the I2C
// bus model (board_i2c.cpp). Internal to the board package.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <pty.h>
#include <simavr/avr_extint.h>
#include <simavr/avr_ioport.h>
#include <simavr/avr_twi.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_cycle_timers.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_interrupts.h>
#include <simavr/sim_io.h>
#include <simavr/sim_irq.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <deque>
#include <exception>
#include <future>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

#include "board/simavr_support.hpp"
#include "hormodular/board/emulated_board.hpp"
#include "hormodular/error.hpp"

// Not in every simavr release: called only when the library has it.
extern "C" void avr_extint_set_strict_lvl_trig(avr_t* avr, uint8_t extint_no, uint8_t strict) __attribute__((weak));

namespace hormodular {

namespace emulation {

using Clock = std::chrono::steady_clock;

constexpr uint32_t kFrequency = 16000000;
constexpr avr_cycle_count_t kCyclesPerUs = kFrequency / 1000000;
constexpr avr_cycle_count_t kSliceCycles = kFrequency / 1000;        // 1 ms: pty I/O and pacing
constexpr avr_cycle_count_t kLockstepCycles = 10 * kCyclesPerUs;     // the two clocks stay within 10 us
constexpr avr_cycle_count_t kStretchLimit = 20 * kFrequency / 1000;  // a slave holding SCL 20 ms is ignored
constexpr std::size_t kInputLimit = 4096;                            // bytes read ahead from the host
constexpr std::size_t kOutputLimit = 1 << 16;                        // bytes kept for a host not reading

// ATmega328P registers (data addresses) and bits.
constexpr avr_io_addr_t kTwbr = 0xB8, kTwsr = 0xB9, kTwar = 0xBA, kTwdr = 0xBB, kTwcr = 0xBC, kTwamr = 0xBD;
constexpr uint8_t kTwint = 0x80, kTwea = 0x40, kTwsta = 0x20, kTwsto = 0x10, kTwen = 0x04;
constexpr avr_io_addr_t kUcsr0a = 0xC0, kUcsr0b = 0xC1, kUcsr0c = 0xC2, kUbrr0l = 0xC4, kUbrr0h = 0xC5;
constexpr uint8_t kRxen0 = 0x10, kU2x0 = 0x02, kUcsz02 = 0x04, kUsbs0 = 0x08;
constexpr avr_io_addr_t kBaudRegisters[4] = {kUcsr0a, kUcsr0c, kUbrr0l, kUbrr0h};
constexpr double kHostBaud = 57600;  // what the host sets; a pty has no baud rate of its own
constexpr uint8_t kTwiVector = 24;   // TWI_vect on the ATmega328P

struct ServoPin {
  char port;
  int bit;
};
constexpr ServoPin kServoPins[8] = {{'B', 0}, {'B', 1}, {'B', 2}, {'B', 3}, {'C', 0}, {'C', 1}, {'C', 2}, {'C', 3}};
constexpr ServoPin kLedPin = {'B', 5};
constexpr int kLedHook = 8;

inline bool fifoFull(const uart_fifo_t& f) {
  return ((f.write + 1u) & (uart_fifo_fifo_size - 1u)) == f.read;
}

// The I2C bus's cycle timer (board_i2c.cpp): runs the next bus step.
avr_cycle_count_t busTimer(avr_t*, avr_cycle_count_t when, void* param);

struct Board;
struct PinHook {
  Board* board = nullptr;
  int channel = 0;  // 0..7 servos, kLedHook the LED
};

struct Board {
  int index = 0;
  avr_t* avr = nullptr;
  avr_twi_t* twi = nullptr;
  avr_uart_t* uart = nullptr;
  bool halted = false;       // the firmware crashed or stopped
  bool initialized = false;  // avr_init() done: avr_terminate() needed
  std::array<PinHook, 9> hooks{};
  std::array<avr_cycle_count_t, 8> rise{};
  std::array<bool, 8> risen{};
  std::array<std::atomic<double>, 8> widths{};
  std::atomic<bool> led{false};
  // Slave side of the I2C bus.
  bool addressed = false;
  bool transmitter = false;
};

}  // namespace emulation

class EmulatedBoards::Impl {
 public:
  Impl(const std::vector<std::string>& elfs, BoardOptions options);
  ~Impl();

  std::string pty;
  BoardOptions options;
  int count = 0;
  std::vector<std::unique_ptr<emulation::Board>> boards;  // created and freed by the simulation thread
  std::atomic<uint64_t> cycles{0};                        // master's cycles since construction
  std::atomic<uint64_t> received{0};
  std::atomic<bool> finished{false};  // the master can no longer run: unplugged, stopped or halted

  mutable std::mutex mutex;
  mutable std::mutex notesMutex;
  Diagnostics notes;  // what happened on the boards since the last takeNotes()
  void note(std::string text) {
    std::lock_guard lock(notesMutex);
    notes.push_back({Diagnostic::Severity::Warning, {}, std::move(text)});
  }
  mutable std::condition_variable cv;
  mutable int waiters = 0;  // guarded by mutex
  bool stop = false;        // guarded by mutex
  bool unplugRequested = false;
  bool unplugged = false;
  bool threadDone = false;   // guarded by mutex
  bool heldForHost = false;  // guarded by mutex: no host has the pty open, the boards wait in reset

  // Simulation thread only.
  void threadMain(std::vector<std::string> elfs, std::promise<void> ready);
  void createBoards(const std::vector<std::string>& elfs);
  void configure(emulation::Board& b);
  void freeBoards();
  void loop();
  void resetBoards();
  void runSlice();
  void step(emulation::Board& b);
  void publish();
  void readHost();
  void writeHost();
  void feedUart();
  bool uartAccepts() const;
  void fixBaud();
  struct WriteHandler {
    avr_io_write_t c = nullptr;
    void* param = nullptr;
  };
  std::array<WriteHandler, 4> baudHandlers{};  // simavr's handlers of kBaudRegisters

  // I2C bus.
  enum class Op { Start, Stop, Byte };
  enum class MasterState { Idle, Started, Transmitter, Receiver, NoAckWrite, NoAckRead };
  void onMasterTwcr(uint8_t v);
  void onSlaveTwcr(uint8_t v);
  avr_cycle_count_t busStep(avr_cycle_count_t when);
  avr_cycle_count_t busBegin();
  void busComplete();
  void busReset();
  bool slaveStretching() const;
  bool slaveMatches(uint8_t address7) const;
  void masterStatus(uint8_t code);
  void slaveEvent(uint8_t code);

  int fd = -1;
  std::thread thread;
  uint64_t cycleBase = 0;
  std::deque<uint8_t> input;    // from the host, not yet given to the UART
  std::vector<uint8_t> output;  // from the UART, not yet written to the pty
  avr_irq_t* uartIn = nullptr;
  bool xoff = false;
  bool feeding = false;

  std::deque<Op> busOps;
  bool busArmed = false;
  bool busActive = false;
  Op busOp = Op::Start;
  MasterState busState = MasterState::Idle;
  bool busAck = false, busRead = false, busMasterAck = false, busSlaveLast = false;
  uint8_t busData = 0;
  bool busStretching = false;
  avr_cycle_count_t busStretchSince = 0;
};

}  // namespace hormodular
