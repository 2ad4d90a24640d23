/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The master board: the serial protocol of docs/spec.md §8 from the PC, servos 0..7 on its own pins,
 * 0x52 relays to the second board over I2C (address 2). */
#include <avr/interrupt.h>
#include <avr/io.h>

#include "board.h"
#include "parser.h"
#include "uart.h"

#define TWI_TIMEOUT 20000 /* polls of TWINT before giving up on a missing slave */

static hm_parser parser;

static uint8_t twi_wait(void) {
  for (uint16_t n = 0; n < TWI_TIMEOUT; ++n)
    if (TWCR & (1u << TWINT)) return 1;
  return 0;
}

/* STOP, and wait until it is on the bus: a START written before TWSTO clears can be lost. */
static void twi_stop(void) {
  TWCR = (1u << TWINT) | (1u << TWEN) | (1u << TWSTO);
  for (uint16_t n = 0; n < TWI_TIMEOUT && (TWCR & (1u << TWSTO)); ++n) {
  }
}

/* START and the address byte; 1 when the slave acknowledged with `expected` (0x18 SLA+W, 0x40 SLA+R). */
static uint8_t twi_start(uint8_t addressByte, uint8_t expected) {
  TWCR = (1u << TWINT) | (1u << TWSTA) | (1u << TWEN);
  if (!twi_wait()) return 0;
  TWDR = addressByte;
  TWCR = (1u << TWINT) | (1u << TWEN);
  return twi_wait() && (TWSR & 0xF8) == expected;
}

/* START, SLA+W, the bytes, STOP. Returns 0 when the slave does not answer (the board keeps going). */
static uint8_t twi_write(uint8_t address, const uint8_t* bytes, uint8_t count) {
  if (!twi_start((uint8_t)(address << 1), 0x18)) goto fail;
  for (uint8_t i = 0; i < count; ++i) {
    TWDR = bytes[i];
    TWCR = (1u << TWINT) | (1u << TWEN);
    if (!twi_wait() || (TWSR & 0xF8) != 0x28) goto fail;
  }
  twi_stop();
  return 1;
fail:
  twi_stop();
  return 0;
}

/* START, SLA+R, count bytes (ACK all but the last), STOP. */
static uint8_t twi_read(uint8_t address, uint8_t* bytes, uint8_t count) {
  if (!twi_start((uint8_t)((address << 1) | 1), 0x40)) goto fail;
  for (uint8_t i = 0; i < count; ++i) {
    TWCR = (uint8_t)((1u << TWINT) | (1u << TWEN) | (i + 1 < count ? (1u << TWEA) : 0));
    if (!twi_wait()) goto fail;
    bytes[i] = TWDR;
  }
  twi_stop();
  return 1;
fail:
  twi_stop();
  return 0;
}

static void on_status(void* ctx) {
  (void)ctx;
  uint8_t status[HM_STATUS_LENGTH];
  board_status(status, parser.rejected, parser.timeouts);
  uart_write_all(status, HM_STATUS_LENGTH);
}

/* A relayed status query reads the slave's answer back and passes it on. */
static void on_relay(void* ctx, const uint8_t* bytes, uint8_t count) {
  (void)ctx;
  const uint8_t ok = twi_write(HM_SLAVE_ADDRESS, bytes, count);
  if (count == 1 && bytes[0] == HM_CMD_STATUS) {
    uint8_t status[HM_STATUS_LENGTH] = {0};
    if (!ok || !twi_read(HM_SLAVE_ADDRESS, status, HM_STATUS_LENGTH)) status[0] = 0; /* 0: no slave */
    uart_write(HM_CMD_RELAY);
    uart_write_all(status, HM_STATUS_LENGTH);
  }
}

static const hm_actions actions = {board_set_all, board_set_joint, on_relay, board_toggle_led, on_status, 0};

int main(void) {
  board_init();
  uart_init();
  TWSR = 0;
  TWBR = (uint8_t)((F_CPU / 400000UL - 16) / 2); /* 400 kHz */
  hm_parser_init(&parser);
  sei();
  uart_write_all((const uint8_t*)HM_BANNER, sizeof HM_BANNER - 1);
  for (;;) {
    int byte;
    while ((byte = uart_read()) >= 0) hm_parser_feed(&parser, (uint8_t)byte, millis16(), &actions);
    hm_parser_poll(&parser, millis16());
    cli();
    if (uart_read_pending()) {
      sei();
      continue;
    }
    idle_until_interrupt(); /* sei + sleep: wakes on a byte or the millisecond tick */
  }
}
