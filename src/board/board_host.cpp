// SPDX-License-Identifier: GPL-3.0-or-later
// The emulated boards' simulation loop: lockstep slices paced to the wall clock, and the bridge
// between the pty and the master's UART (with simavr 1.6's UART traps worked around).
#include "board/board_state.hpp"

namespace hormodular {

using namespace emulation;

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

}  // namespace hormodular
