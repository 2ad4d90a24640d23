/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "uart.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "protocol.h"

#define RING 64 /* a power of two */
static volatile uint8_t ring[RING];
static volatile uint8_t head, tail;

ISR(USART_RX_vect) {
  const uint8_t byte = UDR0;
  const uint8_t next = (uint8_t)((head + 1) & (RING - 1));
  if (next == tail) return; /* full: the byte is lost, the parser's timeout resynchronises */
  ring[head] = byte;
  head = next;
}

void uart_init(void) {
  /* Double speed, rounded: UBRR 34 -> 57143 baud, -0.8 % (truncating would give 33, +2.1 %). */
  const uint16_t ubrr = (uint16_t)((F_CPU + 4UL * HM_BAUD) / (8UL * HM_BAUD) - 1);
  UBRR0H = (uint8_t)(ubrr >> 8);
  UBRR0L = (uint8_t)ubrr;
  UCSR0A = (1u << U2X0);
  UCSR0B = (1u << RXEN0) | (1u << TXEN0) | (1u << RXCIE0);
  UCSR0C = (1u << UCSZ01) | (1u << UCSZ00);
}

int uart_read(void) {
  int byte = -1;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    if (head != tail) {
      byte = ring[tail];
      tail = (uint8_t)((tail + 1) & (RING - 1));
    }
  }
  return byte;
}

void uart_write(uint8_t byte) {
  while (!(UCSR0A & (1u << UDRE0))) {
  }
  UDR0 = byte;
}

void uart_write_all(const uint8_t* bytes, uint8_t count) {
  for (uint8_t i = 0; i < count; ++i) uart_write(bytes[i]);
}

uint8_t uart_read_pending(void) {
  return head != tail;
}
