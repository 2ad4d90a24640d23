// SPDX-License-Identifier: GPL-3.0-or-later
// The emulated control boards on libsimavr 1.6. Everything that touches simavr runs in one thread
// (libsimavr is not thread-safe): creating the AVRs, running them in lockstep, the pty bridge, the
// I2C bus and freeing them. The public methods only read atomics or post requests to that thread.
//
// simavr 1.6 traps worked around here:
//  - its TWI model cannot talk to another simulated AVR (wrong status after SLA+W, TWINT not cleared
//    by writing one, slave address format, no clock stretching): both boards' TWCR write handlers are
//    replaced by a small I2C bus model (master and slave state machines, SCL stretching while the
//    slave's TWINT is set), see the "I2C bus" section;
//  - the UART usleep()s on status polls (flag cleared), drops bytes raised before RXEN (held back),
//    and paces bytes at twice their real time (ignores U2X, counts 11 bits): cycles_per_byte fixed;
//  - a sleeping core usleep()s by default: replaced, pacing to the wall clock is done here;
//  - strict level-triggered INT0/INT1 slow the core ~50x (bug 465): switched off.
#include "hormodular/board/emulated_board.hpp"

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

#include "hormodular/error.hpp"

// Not in every simavr release: called only when the library has it.
extern "C" void avr_extint_set_strict_lvl_trig(avr_t* avr, uint8_t extint_no, uint8_t strict) __attribute__((weak));

namespace hormodular {

namespace {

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

void noSleep(avr_t*, avr_cycle_count_t) {}  // replaces simavr's usleep() while the core sleeps

// simavr's ELF loader chats on stdout ("Loaded 2178 .text ..."): keep its errors and warnings only.
void quietLogger(avr_t* avr, const int level, const char* format, va_list ap) {
  if (level > LOG_WARNING || (avr && avr->log < level)) return;
  std::vfprintf(stderr, format, ap);
}

void installLogger() {
  static std::once_flag once;
  std::call_once(once, [] { avr_global_logger_set(quietLogger); });
}

avr_cycle_count_t lockstepTick(avr_t*, avr_cycle_count_t when, void*) {
  return when + kLockstepCycles;  // bounds how far a sleeping core jumps ahead in one avr_run()
}

std::string errnoText() {
  return std::strerror(errno);
}

// simavr's header declares the FIFO but not its accessors.
bool fifoFull(const uart_fifo_t& f) {
  return ((f.write + 1u) & (uart_fifo_fifo_size - 1u)) == f.read;
}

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

}  // namespace

class EmulatedBoards::Impl {
 public:
  Impl(const std::vector<std::string>& elfs, BoardOptions options);
  ~Impl();

  std::string pty;
  BoardOptions options;
  int count = 0;
  std::vector<std::unique_ptr<Board>> boards;  // created and freed by the simulation thread
  std::atomic<uint64_t> cycles{0};             // master's cycles since construction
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
  void configure(Board& b);
  void freeBoards();
  void loop();
  void resetBoards();
  void runSlice();
  void step(Board& b);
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

// ---------------------------------------------------------------------------------------------
// simavr callbacks

namespace {

void onPin(avr_irq_t*, uint32_t value, void* param) {
  auto* hook = static_cast<PinHook*>(param);
  Board& b = *hook->board;
  if (hook->channel == kLedHook) {
    b.led.store(value != 0, std::memory_order_relaxed);
    return;
  }
  const int c = hook->channel;
  if (value) {
    b.rise[c] = b.avr->cycle;
    b.risen[c] = true;
  } else if (b.risen[c]) {
    b.risen[c] = false;
    b.widths[c].store(static_cast<double>(b.avr->cycle - b.rise[c]) / kCyclesPerUs, std::memory_order_relaxed);
  }
}

void onUartOutput(avr_irq_t*, uint32_t value, void* param) {
  auto* impl = static_cast<EmulatedBoards::Impl*>(param);
  if (impl->output.size() < kOutputLimit) impl->output.push_back(static_cast<uint8_t>(value));
}

void onUartXon(avr_irq_t*, uint32_t, void* param) {
  auto* impl = static_cast<EmulatedBoards::Impl*>(param);
  impl->xoff = false;
  impl->feedUart();
}

void onUartXoff(avr_irq_t*, uint32_t, void* param) {
  static_cast<EmulatedBoards::Impl*>(param)->xoff = true;
}

void masterTwcrWrite(avr_t*, avr_io_addr_t, uint8_t v, void* param) {
  static_cast<EmulatedBoards::Impl*>(param)->onMasterTwcr(v);
}

void slaveTwcrWrite(avr_t*, avr_io_addr_t, uint8_t v, void* param) {
  static_cast<EmulatedBoards::Impl*>(param)->onSlaveTwcr(v);
}

void baudRegisterWrite(avr_t* avr, avr_io_addr_t addr, uint8_t v, void* param) {
  auto* impl = static_cast<EmulatedBoards::Impl*>(param);
  for (std::size_t i = 0; i < 4; ++i)
    if (kBaudRegisters[i] == addr) {
      const auto& h = impl->baudHandlers[i];
      if (h.c)
        h.c(avr, addr, v, h.param);
      else
        avr->data[addr] = v;
    }
  impl->fixBaud();
}

avr_cycle_count_t busTimer(avr_t*, avr_cycle_count_t when, void* param) {
  return static_cast<EmulatedBoards::Impl*>(param)->busStep(when);
}

template <typename T>
T* findModule(avr_t* avr, const char* kind) {
  for (avr_io_t* io = avr->io_port; io; io = io->next)
    if (io->kind && std::strcmp(io->kind, kind) == 0) return reinterpret_cast<T*>(io);
  return nullptr;
}

void freeFirmware(elf_firmware_t& fw) {
  std::free(fw.flash);
  std::free(fw.eeprom);
  std::free(fw.fuse);
  std::free(fw.lockbits);
#if ELF_SYMBOLS
  if (fw.symbol) {
    for (uint32_t i = 0; i < fw.symbolcount; ++i) std::free(fw.symbol[i]);
    std::free(fw.symbol);
  }
#endif
  std::memset(&fw, 0, sizeof fw);
}

// avr_terminate() (1.6) leaves the IRQ pool behind: the pool's array, every IRQ's name and notify
// hooks, and the IRQ arrays avr_alloc_irq() made. The pool lists IRQs in creation order, so an
// allocated array starts at an IRQ that does not directly follow the previous one in memory.
void freeIrqs(avr_t* avr) {
  avr_irq_pool_t& pool = avr->irq_pool;
  std::vector<avr_irq_t*> arrays;
  const avr_irq_t* previous = nullptr;
  for (int i = 0; i < pool.count; ++i) {
    avr_irq_t* irq = pool.irq[i];
    if (irq && (irq->flags & IRQ_FLAG_ALLOC) && (!previous || previous + 1 != irq)) arrays.push_back(irq);
    previous = irq;
  }
  for (int i = 0; i < pool.count; ++i) {
    avr_irq_t* irq = pool.irq[i];
    if (!irq) continue;
    irq->flags &= static_cast<uint8_t>(~IRQ_FLAG_ALLOC);  // the array is freed below, not element-wise
    irq->pool = nullptr;
    avr_free_irq(irq, 1);  // its name and hooks
  }
  for (avr_irq_t* array : arrays) std::free(array);
  std::free(pool.irq);
  pool.irq = nullptr;
  pool.count = 0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Construction and teardown

EmulatedBoards::Impl::Impl(const std::vector<std::string>& elfs, BoardOptions o) : options(o) {
  if (elfs.empty() || elfs.size() > 2)
    throw Error("emulated board: give the master's ELF, or the master's and the slave's (got " +
                std::to_string(elfs.size()) + " files)");
  for (const std::string& elf : elfs)
    if (::access(elf.c_str(), R_OK) != 0)
      throw Error("emulated board: cannot read firmware '" + elf + "': " + errnoText());
  count = static_cast<int>(elfs.size());
  installLogger();

  int slave = -1;
  if (::openpty(&fd, &slave, nullptr, nullptr, nullptr) != 0)
    throw Error("emulated board: openpty failed: " + errnoText());
  termios tio{};
  if (::tcgetattr(slave, &tio) == 0) {
    ::cfmakeraw(&tio);
    ::cfsetispeed(&tio, B57600);
    ::cfsetospeed(&tio, B57600);
    ::tcsetattr(slave, TCSANOW, &tio);
  }
  char name[256] = {};
  if (::ptsname_r(fd, name, sizeof name) != 0) {
    const std::string why = errnoText();
    ::close(slave);
    ::close(fd);
    throw Error("emulated board: ptsname failed: " + why);
  }
  pty = name;
  ::close(slave);  // until a host opens it, the master end reports POLLHUP
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  ::fcntl(fd, F_SETFD, FD_CLOEXEC);

  std::promise<void> ready;
  std::future<void> started = ready.get_future();
  thread = std::thread(&Impl::threadMain, this, elfs, std::move(ready));
  try {
    started.get();
  } catch (...) {
    thread.join();
    ::close(fd);
    throw;
  }
}

EmulatedBoards::Impl::~Impl() {
  {
    std::lock_guard lock(mutex);
    stop = true;
  }
  cv.notify_all();
  if (thread.joinable()) thread.join();
  if (fd >= 0) ::close(fd);
}

void EmulatedBoards::Impl::threadMain(std::vector<std::string> elfs, std::promise<void> ready) {
  ::pthread_setname_np(::pthread_self(), "emulated-board");
  try {
    createBoards(elfs);
  } catch (...) {
    freeBoards();
    ready.set_exception(std::current_exception());
    return;
  }
  ready.set_value();
  try {
    loop();
  } catch (const std::exception& e) {
    note(std::string("emulated board: simulation stopped: ") + e.what());
  }
  freeBoards();
  std::lock_guard lock(mutex);
  finished = true;
  threadDone = true;
  cv.notify_all();
}

void EmulatedBoards::Impl::createBoards(const std::vector<std::string>& elfs) {
  for (std::size_t i = 0; i < elfs.size(); ++i) {
    const std::string& path = elfs[i];
    auto board = std::make_unique<Board>();
    board->index = static_cast<int>(i);
    elf_firmware_t fw;
    std::memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(path.c_str(), &fw) != 0) {
      freeFirmware(fw);
      throw Error("emulated board: '" + path + "' is not a readable AVR ELF file");
    }
    if (fw.flashsize == 0 || !fw.flash) {
      freeFirmware(fw);
      throw Error("emulated board: '" + path + "' holds no program (.text)");
    }
    if (fw.mmcu[0] && std::strcmp(fw.mmcu, "atmega328p") != 0) {
      const std::string mmcu = fw.mmcu;
      freeFirmware(fw);
      throw Error("emulated board: '" + path + "' is built for " + mmcu + ", the boards are ATmega328P");
    }
    board->avr = avr_make_mcu_by_name("atmega328p");
    if (!board->avr) {
      freeFirmware(fw);
      throw Error("emulated board: this libsimavr has no ATmega328P core");
    }
    Board& b = *board;
    boards.push_back(std::move(board));  // freed by freeBoards() from here on
    b.avr->log = LOG_ERROR;
    if (avr_init(b.avr) != 0) {
      freeFirmware(fw);
      throw Error("emulated board: avr_init failed");
    }
    b.initialized = true;
    b.avr->frequency = kFrequency;
    fw.frequency = kFrequency;
    avr_load_firmware(b.avr, &fw);
    freeFirmware(fw);
    b.avr->frequency = kFrequency;
    if (b.avr->flashend < 0x7FFF || b.avr->ramend < 0x8FF)
      throw Error("emulated board: unexpected ATmega328P memory map in libsimavr");

    b.twi = findModule<avr_twi_t>(b.avr, "twi");
    b.uart = findModule<avr_uart_t>(b.avr, "uart");
    if (!b.twi || b.twi->twi.vector != kTwiVector || !b.uart)
      throw Error("emulated board: libsimavr's ATmega328P lacks the expected TWI/UART modules");
    auto& twcr = b.avr->io[AVR_DATA_TO_IO(kTwcr)].w;
    if (twcr.param != b.twi)
      throw Error("emulated board: libsimavr's TWCR handler is not the TWI module's (shared register?)");
    twcr.c = i == 0 ? masterTwcrWrite : slaveTwcrWrite;
    twcr.param = this;

    for (int c = 0; c < 8; ++c) {
      b.hooks[c] = {&b, c};
      avr_irq_t* irq = avr_io_getirq(b.avr, AVR_IOCTL_IOPORT_GETIRQ(kServoPins[c].port), kServoPins[c].bit);
      if (!irq) throw Error("emulated board: no IRQ for a servo pin");
      avr_irq_register_notify(irq, onPin, &b.hooks[c]);
    }
    b.hooks[kLedHook] = {&b, kLedHook};
    avr_irq_t* led = avr_io_getirq(b.avr, AVR_IOCTL_IOPORT_GETIRQ(kLedPin.port), kLedPin.bit);
    if (!led) throw Error("emulated board: no IRQ for the LED pin");
    avr_irq_register_notify(led, onPin, &b.hooks[kLedHook]);

    if (i == 0) {
      avr_irq_register_notify(avr_io_getirq(b.avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), onUartOutput, this);
      avr_irq_register_notify(avr_io_getirq(b.avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), onUartXon, this);
      avr_irq_register_notify(avr_io_getirq(b.avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), onUartXoff, this);
      uartIn = avr_io_getirq(b.avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
      for (std::size_t r = 0; r < 4; ++r) {
        auto& w = b.avr->io[AVR_DATA_TO_IO(kBaudRegisters[r])].w;
        baudHandlers[r] = {w.c, w.param};
        w.c = baudRegisterWrite;
        w.param = this;
      }
    }
    configure(b);
  }
}

// What avr_reset() undoes, applied at creation and after every reset.
void EmulatedBoards::Impl::configure(Board& b) {
  b.avr->sleep = noSleep;
  if (avr_extint_set_strict_lvl_trig) {
    avr_extint_set_strict_lvl_trig(b.avr, 0, 0);
    avr_extint_set_strict_lvl_trig(b.avr, 1, 0);
  }
  if (b.index == 0) {
    uint32_t flags = 0;
    avr_ioctl(b.avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~static_cast<uint32_t>(AVR_UART_FLAG_POLL_SLEEP | AVR_UART_FLAG_STDIO);
    avr_ioctl(b.avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  }
  if (count > 1) avr_cycle_timer_register(b.avr, kLockstepCycles, lockstepTick, nullptr);
  b.risen.fill(false);
  for (auto& w : b.widths) w.store(0.0);
  b.led.store(false);
  b.addressed = b.transmitter = false;
}

void EmulatedBoards::Impl::freeBoards() {
  for (auto& b : boards) {
    if (!b->avr) continue;
    if (b->initialized) {
      avr_terminate(b->avr);
      freeIrqs(b->avr);
    }
    std::free(b->avr);
    b->avr = nullptr;
  }
  boards.clear();
}

void EmulatedBoards::Impl::resetBoards() {
  Board& m = *boards[0];
  const avr_cycle_count_t before = m.avr->cycle;
  for (auto& b : boards) {
    avr_reset(b->avr);
    b->halted = false;
  }
  if (m.avr->cycle < before) cycleBase += before - m.avr->cycle;
  for (auto& b : boards) configure(*b);
  busReset();
  input.clear();
  output.clear();
  xoff = false;
}

// ---------------------------------------------------------------------------------------------
// The simulation loop

void EmulatedBoards::Impl::loop() {
  enum class State { WaitingForHost, Booting, Running };
  State state = State::WaitingForHost;
  bool everRan = false;
  Clock::time_point bootAt{}, wallRef{};
  avr_cycle_count_t simRef = 0;
  const double frequency = kFrequency;

  for (;;) {
    {
      std::unique_lock lock(mutex);
      for (;;) {
        if (stop) return;
        if (unplugRequested && !unplugged) {
          ::close(fd);
          fd = -1;
          unplugged = true;
          cv.notify_all();
        }
        if (!unplugged && !boards[0]->halted) break;
        finished = true;  // nothing will run any more: waiters return
        cv.notify_all();
        cv.wait(lock, [&] { return stop || (unplugRequested && !unplugged); });
      }
    }

    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 0) < 0 && errno != EINTR) p.revents = POLLHUP;
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) {  // no host has the pty open
      if (state != State::WaitingForHost) {
        state = State::WaitingForHost;
        input.clear();
        output.clear();
      }
      std::unique_lock lock(mutex);
      if (!heldForHost) {
        heldForHost = true;
        cv.notify_all();
      }
      cv.wait_for(lock, std::chrono::milliseconds(2), [&] { return stop || unplugRequested; });
      continue;
    }
    if (state == State::WaitingForHost) {
      {
        std::lock_guard lock(mutex);
        heldForHost = false;
      }
      if (everRan) resetBoards();  // a new session: reset, as the board's DTR auto-reset does
      bootAt = Clock::now() + std::chrono::milliseconds(std::max(0, options.bootDelayMs));
      state = State::Booting;
    }
    if (state == State::Booting) {
      const auto now = Clock::now();
      if (now < bootAt) {  // what the host sends meanwhile waits in the pty
        std::unique_lock lock(mutex);
        cv.wait_for(lock, std::min<Clock::duration>(bootAt - now, std::chrono::milliseconds(1)),
                    [&] { return stop || unplugRequested; });
        continue;
      }
      state = State::Running;
      everRan = true;
      wallRef = Clock::now();
      simRef = boards[0]->avr->cycle;
    }

    if (p.revents & POLLIN) readHost();
    feedUart();
    writeHost();

    if (options.realtime) {
      const double sim = static_cast<double>(boards[0]->avr->cycle - simRef) / frequency;
      const double wall = std::chrono::duration<double>(Clock::now() - wallRef).count();
      if (sim > wall) {  // ahead of the wall clock: wait, but wake for the host's bytes
        const double wait = std::min(sim - wall, 0.002);
        pollfd q{fd, static_cast<short>(input.size() < kInputLimit ? POLLIN : 0), 0};
        timespec ts{0, static_cast<long>(wait * 1e9)};
        ::ppoll(&q, 1, &ts, nullptr);
        continue;
      }
      if (wall - sim > 0.1) {  // this machine is too slow: run behind rather than race to catch up
        wallRef = Clock::now();
        simRef = boards[0]->avr->cycle;
      }
    }

    runSlice();
    publish();  // before the bytes go out: a host that got an answer sees the time that made it
    writeHost();
  }
}

void EmulatedBoards::Impl::step(Board& b) {
  const int s = avr_run(b.avr);
  if (s == cpu_Done || s == cpu_Crashed) {
    b.halted = true;
    char pc[8];
    std::snprintf(pc, sizeof pc, "%04x", static_cast<unsigned>(b.avr->pc));
    note("emulated board " + std::to_string(b.index) + ": the firmware " +
         (s == cpu_Crashed ? "crashed" : "stopped (sleep with interrupts off?)") + " at pc 0x" + pc);
  }
}

void EmulatedBoards::Impl::runSlice() {
  Board& m = *boards[0];
  const avr_cycle_count_t target = m.avr->cycle + kSliceCycles;
  if (count == 1) {
    while (!m.halted && m.avr->cycle < target) step(m);
    return;
  }
  Board& s = *boards[1];
  while (!m.halted && m.avr->cycle < target) {
    const avr_cycle_count_t sub = std::min(target, m.avr->cycle + kLockstepCycles);
    while (!m.halted && m.avr->cycle < sub) step(m);
    while (!s.halted && s.avr->cycle < m.avr->cycle) step(s);
  }
}

void EmulatedBoards::Impl::publish() {
  cycles.store(cycleBase + boards[0]->avr->cycle);
  std::lock_guard lock(mutex);
  if (waiters > 0) cv.notify_all();
}

void EmulatedBoards::Impl::readHost() {
  uint8_t buffer[256];
  while (input.size() < kInputLimit) {
    const ssize_t n = ::read(fd, buffer, std::min(sizeof buffer, kInputLimit - input.size()));
    if (n <= 0) break;  // EAGAIN, or EIO when the host just closed (seen as POLLHUP next time)
    input.insert(input.end(), buffer, buffer + n);
  }
  feedUart();
}

void EmulatedBoards::Impl::writeHost() {
  while (!output.empty()) {
    const ssize_t n = ::write(fd, output.data(), output.size());
    if (n <= 0) {
      if (n < 0 && errno != EAGAIN && errno != EINTR) output.clear();  // host gone
      return;
    }
    output.erase(output.begin(), output.begin() + n);
  }
}

bool EmulatedBoards::Impl::uartAccepts() const {
  const Board& m = *boards[0];
  // simavr drops bytes given before the firmware enables the receiver: keep them until then.
  return !m.halted && (m.avr->data[kUcsr0b] & kRxen0) && !fifoFull(m.uart->input);
}

// simavr 1.6 paces the UART (receive and transmit) at cycles_per_byte, computed ignoring U2X and
// with 11 bits a byte: at 57600 baud with U2X a byte took 374 us instead of 170..175 us. Recomputed
// from the registers after every write to them. Received bytes come at the host's pace: when the
// board's rate is near the host's 57600, the faster of the two is used, so a host that fills the
// line does not see the board fall behind because of the board's baud error.
void EmulatedBoards::Impl::fixBaud() {
  Board& m = *boards[0];
  const uint8_t* d = m.avr->data;
  const unsigned ubrr = ((d[kUbrr0h] & 0x0Fu) << 8) | d[kUbrr0l];
  unsigned dataBits = 5 + ((d[kUcsr0c] >> 1) & 3u);
  if (dataBits == 8 && (d[kUcsr0b] & kUcsz02)) dataBits = 9;
  const unsigned bits = 1 + dataBits + (((d[kUcsr0c] >> 4) & 3u) ? 1 : 0) + ((d[kUcsr0c] & kUsbs0) ? 2 : 1);
  avr_cycle_count_t cycles = avr_cycle_count_t{bits} * ((d[kUcsr0a] & kU2x0) ? 8 : 16) * (ubrr + 1);
  const double host = 10.0 * kFrequency / kHostBaud;
  if (bits == 10 && std::abs(static_cast<double>(cycles) - host) < 0.05 * host)
    cycles = std::min(cycles, static_cast<avr_cycle_count_t>(host));
  m.uart->cycles_per_byte = cycles;
}

void EmulatedBoards::Impl::feedUart() {
  if (feeding || boards.empty()) return;
  feeding = true;
  // XOFF stops us; XON is not re-signalled for every byte the firmware takes, so a FIFO with room
  // again also resumes.
  if (xoff && !fifoFull(boards[0]->uart->input)) xoff = false;
  while (!input.empty() && !xoff && uartAccepts()) {
    const uint8_t byte = input.front();
    input.pop_front();
    received.fetch_add(1);
    avr_raise_irq(uartIn, byte);
  }
  feeding = false;
}

// ---------------------------------------------------------------------------------------------
// I2C bus: the master's TWI (board 0) and the slave's (board 1, if any), register level.
//
// A TWCR write with TWINT set queues a bus operation (START, STOP or one byte: SLA+R/W, data out,
// data in). Operations run one after the other on the master's clock, each lasting its SCL bit
// times (16 + 2 TWBR 4^TWPS cycles per bit), and each waits while the slave holds SCL low, i.e. while
// its TWINT is set (clock stretching). Their end sets the master's status (0x08 0x10 0x18 0x20
// 0x28 0x30 0x40 0x48 0x50 0x58) and TWINT, and gives the slave its status (0x60 0x80 0x88 0xA0
// 0xA8 0xB8 0xC0 0xC8) and TWI interrupt.

void EmulatedBoards::Impl::onMasterTwcr(uint8_t v) {
  Board& m = *boards[0];
  uint8_t* twcr = &m.avr->data[kTwcr];
  const bool go = v & kTwint;  // writing one clears TWINT and starts the next operation
  uint8_t reg = static_cast<uint8_t>(v & ~kTwint);
  if (go)
    avr_clear_interrupt(m.avr, &m.twi->twi);
  else
    reg |= *twcr & kTwint;
  *twcr = reg;
  if (!(reg & kTwen)) {
    busReset();
    return;
  }
  if (!go) return;
  if (reg & kTwsto) busOps.push_back(Op::Stop);
  if (reg & kTwsta) busOps.push_back(Op::Start);
  if (!(reg & (kTwsto | kTwsta))) busOps.push_back(Op::Byte);
  if (!busArmed) {
    busArmed = true;
    avr_cycle_timer_register(m.avr, 1, busTimer, this);
  }
}

void EmulatedBoards::Impl::onSlaveTwcr(uint8_t v) {
  Board& s = *boards[1];
  uint8_t* twcr = &s.avr->data[kTwcr];
  const bool go = v & kTwint;
  uint8_t reg = static_cast<uint8_t>(v & ~(kTwint | kTwsto | kTwsta));  // TWSTO: error recovery, self-clearing
  if (go)
    avr_clear_interrupt(s.avr, &s.twi->twi);  // releases SCL
  else
    reg |= *twcr & kTwint;
  *twcr = reg;
  if (!(reg & kTwen)) s.addressed = false;
}

void EmulatedBoards::Impl::busReset() {
  if (boards.empty()) return;
  Board& m = *boards[0];
  if (busArmed) avr_cycle_timer_cancel(m.avr, busTimer, this);
  busOps.clear();
  busArmed = busActive = busStretching = false;
  busState = MasterState::Idle;
  m.avr->data[kTwsr] = static_cast<uint8_t>((m.avr->data[kTwsr] & 0x07) | 0xF8);
}

bool EmulatedBoards::Impl::slaveStretching() const {
  if (count < 2) return false;
  const Board& s = *boards[1];
  const uint8_t twcr = s.avr->data[kTwcr];
  return !s.halted && (twcr & kTwen) && (twcr & kTwint);
}

bool EmulatedBoards::Impl::slaveMatches(uint8_t address7) const {
  if (count < 2 || address7 == 0) return false;  // no general call
  const Board& s = *boards[1];
  const uint8_t* d = s.avr->data;
  if (s.halted || !(d[kTwcr] & kTwen) || !(d[kTwcr] & kTwea)) return false;
  const uint8_t mask = static_cast<uint8_t>(~(d[kTwamr] >> 1) & 0x7F);
  return ((d[kTwar] >> 1) & mask) == (address7 & mask);
}

void EmulatedBoards::Impl::masterStatus(uint8_t code) {
  Board& m = *boards[0];
  m.avr->data[kTwsr] = static_cast<uint8_t>((m.avr->data[kTwsr] & 0x07) | code);
  avr_raise_interrupt(m.avr, &m.twi->twi);  // sets TWINT (and interrupts if TWIE)
}

void EmulatedBoards::Impl::slaveEvent(uint8_t code) {
  Board& s = *boards[1];
  s.avr->data[kTwsr] = static_cast<uint8_t>((s.avr->data[kTwsr] & 0x07) | code);
  avr_raise_interrupt(s.avr, &s.twi->twi);  // TWINT set: the slave now holds SCL low
}

avr_cycle_count_t EmulatedBoards::Impl::busStep(avr_cycle_count_t when) {
  if (busActive) {
    busActive = false;
    busComplete();
  }
  if (busOps.empty()) {
    busArmed = false;
    return 0;
  }
  if (slaveStretching()) {
    if (!busStretching) {
      busStretching = true;
      busStretchSince = when;
    }
    if (when - busStretchSince < kStretchLimit) return when + kCyclesPerUs;
  }
  busStretching = false;
  busOp = busOps.front();
  busOps.pop_front();
  busActive = true;
  return when + busBegin();
}

// Samples what the operation sends; returns its length in cycles.
avr_cycle_count_t EmulatedBoards::Impl::busBegin() {
  const uint8_t* md = boards[0]->avr->data;
  const avr_cycle_count_t prescale = avr_cycle_count_t{1} << (2 * (md[kTwsr] & 0x03));
  const avr_cycle_count_t bit = 16 + 2 * static_cast<avr_cycle_count_t>(md[kTwbr]) * prescale;
  if (busOp != Op::Byte) return bit;
  const Board* s = count > 1 ? boards[1].get() : nullptr;
  switch (busState) {
    case MasterState::Started:
      busData = md[kTwdr];
      busRead = busData & 1;
      busAck = slaveMatches(static_cast<uint8_t>(busData >> 1));
      break;
    case MasterState::Transmitter:
      busData = md[kTwdr];
      busAck = s && s->addressed && !s->transmitter && (s->avr->data[kTwcr] & kTwea);
      break;
    case MasterState::Receiver:
    case MasterState::NoAckRead:
      busMasterAck = md[kTwcr] & kTwea;
      if (busState == MasterState::Receiver && s && s->addressed && s->transmitter) {
        busData = s->avr->data[kTwdr];
        busSlaveLast = !(s->avr->data[kTwcr] & kTwea);
      } else {
        busData = 0xFF;  // nobody drives SDA
        busSlaveLast = false;
      }
      break;
    default:
      busAck = false;
      break;
  }
  return 9 * bit;
}

void EmulatedBoards::Impl::busComplete() {
  Board* s = count > 1 ? boards[1].get() : nullptr;
  Board& m = *boards[0];
  auto releaseSlave = [&] {  // STOP or repeated START seen by the slave
    if (s && s->addressed && !s->transmitter) slaveEvent(0xA0);
    if (s) s->addressed = false;
  };
  switch (busOp) {
    case Op::Start:
      releaseSlave();
      masterStatus(busState == MasterState::Idle ? 0x08 : 0x10);
      busState = MasterState::Started;
      return;
    case Op::Stop:
      releaseSlave();
      m.avr->data[kTwcr] &= static_cast<uint8_t>(~kTwsto);
      m.avr->data[kTwsr] = static_cast<uint8_t>((m.avr->data[kTwsr] & 0x07) | 0xF8);  // no TWINT after STOP
      busState = MasterState::Idle;
      return;
    case Op::Byte:
      break;
  }
  switch (busState) {
    case MasterState::Started:
      if (busAck) {
        s->addressed = true;
        s->transmitter = busRead;
        slaveEvent(busRead ? 0xA8 : 0x60);
        busState = busRead ? MasterState::Receiver : MasterState::Transmitter;
        masterStatus(busRead ? 0x40 : 0x18);
      } else {
        busState = busRead ? MasterState::NoAckRead : MasterState::NoAckWrite;
        masterStatus(busRead ? 0x48 : 0x20);
      }
      return;
    case MasterState::Transmitter:
      if (s && s->addressed && !s->transmitter) {
        s->avr->data[kTwdr] = busData;
        slaveEvent(busAck ? 0x80 : 0x88);
        if (!busAck) s->addressed = false;
      }
      masterStatus(busAck ? 0x28 : 0x30);
      return;
    case MasterState::NoAckWrite:
      masterStatus(0x30);
      return;
    case MasterState::Receiver:
    case MasterState::NoAckRead:
      m.avr->data[kTwdr] = busData;
      if (busState == MasterState::Receiver && s && s->addressed && s->transmitter) {
        const uint8_t code = !busMasterAck ? 0xC0 : (busSlaveLast ? 0xC8 : 0xB8);
        slaveEvent(code);
        if (code != 0xB8) s->addressed = false;
      }
      masterStatus(busMasterAck ? 0x50 : 0x58);
      return;
    case MasterState::Idle:
      return;  // TWINT written without a START: nothing happens on the bus
  }
}

// ---------------------------------------------------------------------------------------------
// Public API

EmulatedBoards::EmulatedBoards(const std::vector<std::string>& elfs, BoardOptions options)
    : impl_(std::make_unique<Impl>(elfs, options)) {}

EmulatedBoards::~EmulatedBoards() = default;

const std::string& EmulatedBoards::ptyPath() const {
  return impl_->pty;
}

int EmulatedBoards::boards() const {
  return impl_->count;
}

std::array<double, 8> EmulatedBoards::pulseWidthsUs(int board) const {
  std::array<double, 8> widths{};
  if (board < 0 || board >= impl_->count) throw std::out_of_range("emulated board: no board " + std::to_string(board));
  // The Board objects live as long as the thread (freed at its end, after the destructor's join).
  std::lock_guard lock(impl_->mutex);
  if (impl_->boards.size() <= static_cast<std::size_t>(board)) return widths;
  const Board& b = *impl_->boards[board];
  for (int c = 0; c < 8; ++c) widths[c] = b.widths[c].load(std::memory_order_relaxed);
  return widths;
}

Diagnostics EmulatedBoards::takeNotes() {
  std::lock_guard lock(impl_->notesMutex);
  return std::exchange(impl_->notes, {});
}

bool EmulatedBoards::led(int board) const {
  if (board < 0 || board >= impl_->count) throw std::out_of_range("emulated board: no board " + std::to_string(board));
  std::lock_guard lock(impl_->mutex);
  if (impl_->boards.size() <= static_cast<std::size_t>(board)) return false;
  return impl_->boards[board]->led.load(std::memory_order_relaxed);
}

double EmulatedBoards::simulatedSeconds() const {
  return static_cast<double>(impl_->cycles.load()) / kFrequency;
}

uint64_t EmulatedBoards::bytesReceived() const {
  return impl_->received.load();
}

void EmulatedBoards::waitForSimulatedTime(double seconds) const {
  const double target = seconds * kFrequency;
  std::unique_lock lock(impl_->mutex);
  ++impl_->waiters;
  impl_->cv.wait(lock, [&] {
    return impl_->stop || impl_->finished.load() || static_cast<double>(impl_->cycles.load()) >= target;
  });
  --impl_->waiters;
}

bool EmulatedBoards::waitForBytesReceived(uint64_t count, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(impl_->mutex);
  ++impl_->waiters;
  const bool received = impl_->cv.wait_for(
      lock, timeout, [&] { return impl_->received.load() >= count || impl_->stop || impl_->finished.load(); });
  --impl_->waiters;
  return received && impl_->received.load() >= count;
}

bool EmulatedBoards::waitUntilStopped(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(impl_->mutex);
  ++impl_->waiters;
  const bool stopped = impl_->cv.wait_for(lock, timeout, [&] { return impl_->stop || impl_->finished.load(); });
  --impl_->waiters;
  return stopped;
}

bool EmulatedBoards::waitUntilHeldForHost(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(impl_->mutex);
  ++impl_->waiters;
  const bool held = impl_->cv.wait_for(lock, timeout, [&] { return impl_->heldForHost; });
  --impl_->waiters;
  return held;
}

void EmulatedBoards::unplug() {
  std::unique_lock lock(impl_->mutex);
  impl_->unplugRequested = true;
  impl_->cv.notify_all();
  impl_->cv.wait(lock, [&] { return impl_->unplugged || impl_->threadDone; });
  if (!impl_->unplugged && impl_->fd >= 0) {  // the thread is gone: nobody else uses the fd
    ::close(impl_->fd);
    impl_->fd = -1;
    impl_->unplugged = true;
  }
}

}  // namespace hormodular
