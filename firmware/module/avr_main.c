/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The module's microcontroller: an ATmega2560 at 16 MHz (docs/hardware.md "A module of its own").
 *
 *  - One UART per connector, 250 000 baud 8N1 (exact at 16 MHz): USART0 front, USART1 right,
 *    USART2 back, USART3 left. A connector's link is its TX and RX pins crossed with the
 *    neighbour's, so a hormone reaches only the module bolted there.
 *  - Timer1 makes the servo pulse on OC1A (PB5): 20 ms frames, 0.5 us steps, 544..2400 us for
 *    0..180 degrees (the joint's -90..90). Each frame is a control step; every fifth (100 ms) a
 *    communication step.
 *  - The IMU's orientation in quarter turns (roll, pitch, yaw) is in EEPROM bytes 0..2, read at
 *    every communication step (written when the module is bolted in; the emulator writes what the
 *    simulated IMU reads, also when a scenario bolts the module's part on another way);
 *    EEPROM byte 3 bit 0 set: a configuration without a table holds still (no default gait).
 *  - What the module knows is in `status` (hm_status), whose address is in GPIOR1 and GPIOR2.
 *  - The gait tables and the module rule are in flash (module_gaits.c, written by `hormodular
 *    module-firmware`).
 * Received bytes are queued by the RX interrupts with their frame tick and handed to the module
 * program in the main loop, which sleeps while there is nothing to do. */
#include <avr/eeprom.h>
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <util/atomic.h>

#include "../common/protocol.h"
#include "module.h"
#include "module_gaits.h"

#define BAUD_REGISTER 3                         /* 16 MHz / (16 * 250000) - 1 */
#define FRAME_TICKS (HM_SERVO_FRAME_MS * 2000U) /* at 0.5 us */
#define FRAME_SECONDS (HM_SERVO_FRAME_MS / 1000.0f)
#define RX_QUEUE 64 /* bytes per connector: a step's 51 and some */

typedef struct {
  volatile uint8_t head, tail;
  uint8_t bytes[RX_QUEUE];
} rx_queue;

static rx_queue rx[HM_CONNECTORS];
static volatile uint8_t rx_lost;
static volatile uint32_t frames; /* 20 ms frames since power-on */
static uint8_t tx_length[HM_CONNECTORS], tx_next[HM_CONNECTORS];
static uint8_t tx[HM_CONNECTORS][HM_OUTBOX_BYTES];
static hm_module module;
static uint8_t quiet_frames[HM_CONNECTORS];
static hm_status status;

static void rx_put(uint8_t c, uint8_t byte) {
  rx_queue* q = &rx[c];
  const uint8_t next = (uint8_t)((q->head + 1) % RX_QUEUE);
  if (next == q->tail) {
    ++rx_lost;
    return;
  }
  q->bytes[q->head] = byte;
  q->head = next;
}

#define UART(n)                                               \
  ISR(USART##n##_RX_vect) {                                   \
    rx_put(n, UDR##n);                                        \
  }                                                           \
  ISR(USART##n##_UDRE_vect) {                                 \
    if (tx_next[n] < tx_length[n])                            \
      UDR##n = tx[n][tx_next[n]++];                           \
    else                                                      \
      UCSR##n##B &= (uint8_t)~_BV(UDRIE##n);                  \
  }                                                           \
  static void uart##n##_init(void) {                          \
    UBRR##n = BAUD_REGISTER;                                  \
    UCSR##n##C = _BV(UCSZ##n##1) | _BV(UCSZ##n##0);           \
    UCSR##n##B = _BV(RXEN##n) | _BV(TXEN##n) | _BV(RXCIE##n); \
  }                                                           \
  static void uart##n##_send(void) {                          \
    UCSR##n##B |= _BV(UDRIE##n);                              \
  }
UART(0)
UART(1)
UART(2)
UART(3)

ISR(TIMER1_OVF_vect) {
  ++frames;
}

static void servo_set(float joint_deg) {
  float angle = joint_deg + HM_ANGLE_START;
  if (angle < 0) angle = 0;
  if (angle > HM_ANGLE_MAX) angle = HM_ANGLE_MAX;
  const float pulse_us = HM_PULSE_MIN_US + angle * ((float)(HM_PULSE_MAX_US - HM_PULSE_MIN_US) / HM_ANGLE_MAX);
  OCR1A = (uint16_t)(pulse_us * 2.0f + 0.5f);
}

static void send_outboxes(void) {
  for (uint8_t c = 0; c < HM_CONNECTORS; ++c) {
    hm_port* port = &module.ports[c];
    if (tx_next[c] < tx_length[c]) { /* the last step's frames are still going: this step's wait */
      port->outbox_length = 0;
      continue;
    }
    for (uint8_t i = 0; i < port->outbox_length; ++i) tx[c][i] = port->outbox[i];
    tx_length[c] = port->outbox_length;
    tx_next[c] = 0;
    port->outbox_length = 0;
  }
  uart0_send();
  uart1_send();
  uart2_send();
  uart3_send();
}

static hm_orientation read_orientation(void) {
  const hm_orientation imu = {eeprom_read_byte((const uint8_t*)0) & 3, eeprom_read_byte((const uint8_t*)1) & 3,
                              eeprom_read_byte((const uint8_t*)2) & 3};
  return imu;
}

static void drain_links(float now) {
  for (uint8_t c = 0; c < HM_CONNECTORS; ++c) {
    rx_queue* q = &rx[c];
    uint8_t heard = 0;
    while (q->tail != q->head) {
      hm_module_receive(&module, c, q->bytes[q->tail], now);
      q->tail = (uint8_t)((q->tail + 1) % RX_QUEUE);
      heard = 1;
    }
    if (heard) {
      quiet_frames[c] = 0;
    } else if (quiet_frames[c] < 2 && ++quiet_frames[c] == 2) {
      hm_module_link_quiet(&module, c); /* 20 ms without a byte: a frame begun is cut off */
    }
  }
}

/* CPU cycles since power-on, modulo 2^32 (Timer1 counts 0.5 us, 8 cycles): differences are exact. */
static uint32_t cycle_count(void) {
  uint32_t at_frames;
  uint16_t ticks;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    ticks = TCNT1;
    at_frames = frames;
    if (TIFR1 & _BV(TOV1)) { /* it wrapped and its interrupt is still waiting */
      ticks = TCNT1;
      ++at_frames;
    }
  }
  return (at_frames * FRAME_TICKS + ticks) * 8u;
}

int main(void) {
  const uint8_t no_default_gait = eeprom_read_byte((const uint8_t*)3) & 1;
  /* A neighbour's phase, sent in its communication step at its frame's time, is drained and stamped
   * at the start of the next frame here: one frame after the time it holds. */
  hm_module_init(&module, &hm_module_gaits, &hm_module_rule, hm_module_gait_model, (uint8_t)!no_default_gait,
                 FRAME_SECONDS);
  module.cycles = cycle_count;
  hm_module_status(&module, &status);
  status.step = -1;
  GPIOR1 = (uint8_t)(uintptr_t)&status;
  GPIOR2 = (uint8_t)((uintptr_t)&status >> 8);
  hm_module_set_orientation(&module, read_orientation());

  DDRB |= _BV(PB5);
  TCCR1A = _BV(COM1A1) | _BV(WGM11);            /* fast PWM, TOP = ICR1 */
  TCCR1B = _BV(WGM13) | _BV(WGM12) | _BV(CS11); /* /8: 0.5 us */
  ICR1 = FRAME_TICKS - 1;
  servo_set(0);
  TIMSK1 = _BV(TOIE1);
  uart0_init();
  uart1_init();
  uart2_init();
  uart3_init();
  set_sleep_mode(SLEEP_MODE_IDLE);
  sei();

  uint32_t done = 0;
  uint32_t frame_count = 0;
  int32_t step = 0;
  for (;;) {
    uint32_t now_frames;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
      now_frames = frames;
    }
    if (now_frames == done) {
      sleep_mode();
      continue;
    }
    ++done;
    ++frame_count;
    const float now = (float)frame_count * FRAME_SECONDS;
    drain_links(now);
    uint32_t start;
    if (frame_count % HM_FRAMES_PER_COMMUNICATION == 0) {
      start = cycle_count();
      hm_module_set_orientation(&module, read_orientation());
      hm_module_communicate(&module, step, now);
      send_outboxes();
      const uint32_t busiest = status.busiest_communication_cycles, control = status.busiest_control_cycles;
      hm_module_status(&module, &status);
      const uint32_t took = cycle_count() - start;
      status.busiest_communication_cycles = took > busiest ? took : busiest;
      status.busiest_control_cycles = control;
      status.step = step++;
    }
    start = cycle_count();
    servo_set(hm_module_control(&module, now));
    const uint32_t took = cycle_count() - start;
    if (took > status.busiest_control_cycles) status.busiest_control_cycles = took;
  }
}
