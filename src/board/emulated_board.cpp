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
#include "board/board_state.hpp"

namespace hormodular {

using namespace emulation;

namespace emulation {

void noSleep(avr_t*, avr_cycle_count_t) {}

namespace {
// simavr's ELF loader chats on stdout ("Loaded 2178 .text ..."): keep its errors and warnings only.
void quietLogger(avr_t* avr, const int level, const char* format, va_list ap) {
  if (level > LOG_WARNING || (avr && avr->log < level)) return;
  std::vfprintf(stderr, format, ap);
}
}  // namespace

void installLogger() {
  static std::once_flag once;
  std::call_once(once, [] { avr_global_logger_set(quietLogger); });
}

}  // namespace emulation

namespace {

avr_cycle_count_t lockstepTick(avr_t*, avr_cycle_count_t when, void*) {
  return when + kLockstepCycles;  // bounds how far a sleeping core jumps ahead in one avr_run()
}

std::string errnoText() {
  return std::strerror(errno);
}

// simavr's header declares the FIFO but not its accessors.
}  // namespace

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

template <typename T>
T* findModule(avr_t* avr, const char* kind) {
  for (avr_io_t* io = avr->io_port; io; io = io->next)
    if (io->kind && std::strcmp(io->kind, kind) == 0) return reinterpret_cast<T*>(io);
  return nullptr;
}

}  // namespace

namespace emulation {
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
}  // namespace emulation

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
