// SPDX-License-Identifier: GPL-3.0-or-later
#include "board/board_state.hpp"

namespace hormodular {

using namespace emulation;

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

avr_cycle_count_t emulation::busTimer(avr_t*, avr_cycle_count_t when, void* param) {
  return static_cast<EmulatedBoards::Impl*>(param)->busStep(when);
}

}  // namespace hormodular
