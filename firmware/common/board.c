/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "board.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <util/atomic.h>

/* Pins 8, 9, 10, 11 are PB0..PB3; A0..A3 are PC0..PC3. */
static volatile uint8_t* const kPort[HM_SERVOS] = {&PORTB, &PORTB, &PORTB, &PORTB, &PORTC, &PORTC, &PORTC, &PORTC};
static const uint8_t kBit[HM_SERVOS] = {0, 1, 2, 3, 0, 1, 2, 3};

static volatile uint16_t ticks[HM_SERVOS]; /* pulse widths in Timer1 ticks of 0.5 us */
static uint8_t angles[HM_SERVOS];
static volatile int8_t channel = -1; /* the channel whose pulse is high, -1 between frames */
static volatile uint16_t ms;
static uint8_t led;

#define LED_BIT 5 /* pin 13 = PB5 */
#define TICKS_PER_US 2

void servo_set(uint8_t c, uint8_t angle) {
  if (c >= HM_SERVOS || angle > HM_ANGLE_MAX) return;
  angles[c] = angle;
  const uint16_t t = (uint16_t)(hm_pulse_us(angle) * TICKS_PER_US);
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    ticks[c] = t;
  }
}

/* One pulse after the other, as the Arduino Servo library does, then wait out the 20 ms frame.
 * Timer1 runs in CTC mode, so each compare match ends one segment exactly OCR1A + 1 ticks after
 * the previous one: the pins change at the same latency on both edges and the widths are exact. */
static volatile uint16_t used; /* ticks of the current frame spent on pulses */

ISR(TIMER1_COMPA_vect) {
  const int8_t previous = channel;
  const int8_t next = (int8_t)(previous + 1);
  if (next < HM_SERVOS) {
    const uint16_t t = ticks[next];
    OCR1A = t - 1;
    used += t;
  } else {
    OCR1A = (uint16_t)(HM_FRAME_US * TICKS_PER_US - used - 1);
    used = 0;
  }
  /* Both edges as close together as possible, at the same point of every interrupt: the widths
   * stay what the timer counted. */
  if (previous >= 0) *kPort[previous] &= (uint8_t) ~(1u << kBit[previous]);
  if (next < HM_SERVOS) *kPort[next] |= (uint8_t)(1u << kBit[next]);
  channel = next < HM_SERVOS ? next : -1;
}

ISR(TIMER0_COMPA_vect) {
  ++ms;
}

uint16_t millis16(void) {
  uint16_t now;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    now = ms;
  }
  return now;
}

void led_toggle(void) {
  led = !led;
  if (led)
    PORTB |= (uint8_t)(1u << LED_BIT);
  else
    PORTB &= (uint8_t) ~(1u << LED_BIT);
}

void board_init(void) {
  DDRB |= 0x0F | (1u << LED_BIT);
  DDRC |= 0x0F;
  for (uint8_t c = 0; c < HM_SERVOS; ++c) servo_set(c, HM_ANGLE_START);
  TCCR1A = 0;
  TCCR1B = (1u << WGM12) | (1u << CS11); /* CTC, TOP = OCR1A, prescaler 8 */
  OCR1A = 100;
  TIMSK1 = (1u << OCIE1A);
  /* Timer0: 1 kHz tick. */
  TCCR0A = (1u << WGM01);
  TCCR0B = (1u << CS01) | (1u << CS00); /* prescaler 64 */
  OCR0A = 249;
  TIMSK0 = (1u << OCIE0A);
}

void idle_until_interrupt(void) {
  set_sleep_mode(SLEEP_MODE_IDLE);
  sleep_enable();
  sei();
  sleep_cpu();
  sleep_disable();
}

void board_set_all(void* ctx, const uint8_t a[HM_SERVOS]) {
  (void)ctx;
  for (uint8_t c = 0; c < HM_SERVOS; ++c) servo_set(c, a[c]);
}

void board_set_joint(void* ctx, uint8_t joint, uint8_t angle) {
  (void)ctx;
  servo_set(joint, angle);
}

void board_toggle_led(void* ctx) {
  (void)ctx;
  led_toggle();
}

void board_status(uint8_t out[HM_STATUS_LENGTH], uint8_t rejected, uint8_t timeouts) {
  out[0] = HM_CMD_STATUS;
  for (uint8_t c = 0; c < HM_SERVOS; ++c) out[1 + c] = angles[c];
  out[9] = led;
  out[10] = rejected;
  out[11] = timeouts;
}
