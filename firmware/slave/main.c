/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The second board: I2C slave at address 2. The master relays whole commands to it (0x52 n …);
 * they drive its servos 0..7 — the robot's joints 8..15. A read answers the status of the last
 * 0x53 it was sent. */
#include <avr/interrupt.h>
#include <avr/io.h>

#include "board.h"
#include "parser.h"

#define RING 64
static volatile uint8_t ring[RING];
static volatile uint8_t head, tail, overruns;
static volatile uint8_t status[HM_STATUS_LENGTH];
static volatile uint8_t statusIndex;
static volatile uint8_t statusRequested;
static hm_parser parser;

#define ACK ((1u << TWINT) | (1u << TWEA) | (1u << TWEN) | (1u << TWIE))

ISR(TWI_vect) {
  switch (TWSR & 0xF8) {
    case 0x60: /* own SLA+W */
    case 0x68:
      break;
    case 0x80: { /* data received, ACK returned */
      const uint8_t next = (uint8_t)((head + 1) & (RING - 1));
      if (next != tail) {
        ring[head] = TWDR;
        head = next;
      } else {
        ++overruns;
      }
      break;
    }
    case 0xA8: /* own SLA+R: hold the clock (TWINT stays set) until the main loop has run every */
    case 0xB0: /* command received before it, so the status answered is current */
      statusRequested = 1;
      TWCR = (1u << TWEA) | (1u << TWEN);
      return;
    case 0xB8: /* data sent, ACK received: next byte */
      TWDR = statusIndex < HM_STATUS_LENGTH ? status[statusIndex++] : 0;
      break;
    default: /* STOP (0xA0), NACK after the last byte (0xC0, 0xC8), errors */
      break;
  }
  TWCR = ACK;
}

static int ring_read(void) {
  int byte = -1;
  cli();
  if (head != tail) {
    byte = ring[tail];
    tail = (uint8_t)((tail + 1) & (RING - 1));
  }
  sei();
  return byte;
}

static void on_status(void* ctx) {
  (void)ctx;
  uint8_t next[HM_STATUS_LENGTH];
  board_status(next, parser.rejected, parser.timeouts);
  cli();
  for (uint8_t i = 0; i < HM_STATUS_LENGTH; ++i) status[i] = next[i];
  sei();
}

static void on_relay(void* ctx, const uint8_t* bytes, uint8_t count) {
  (void)ctx;
  (void)bytes;
  (void)count;
  ++parser.rejected; /* nothing behind the second board */
}

static const hm_actions actions = {board_set_all, board_set_joint, on_relay, board_toggle_led, on_status, 0};

int main(void) {
  board_init();
  hm_parser_init(&parser);
  on_status(0);
  TWAR = (uint8_t)(HM_SLAVE_ADDRESS << 1);
  TWCR = ACK;
  sei();
  for (;;) {
    int byte;
    while ((byte = ring_read()) >= 0) hm_parser_feed(&parser, (uint8_t)byte, millis16(), &actions);
    hm_parser_poll(&parser, millis16());
    cli();
    if (head != tail) {
      sei();
      continue;
    }
    if (statusRequested) { /* every earlier command is done: answer the read */
      statusRequested = 0;
      statusIndex = 0;
      TWDR = status[statusIndex++];
      TWCR = ACK;
      sei();
      continue;
    }
    idle_until_interrupt();
  }
}
