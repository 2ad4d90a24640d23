/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Hardware of the SkyMega / Arduino-compatible ATmega328P board at 16 MHz, shared by the master
 * and slave firmware: servos on Timer1, a millisecond clock on Timer0, the LED on pin 13. */
#ifndef HORMODULAR_FIRMWARE_BOARD_H
#define HORMODULAR_FIRMWARE_BOARD_H

#include <stdint.h>

#include "protocol.h"

void board_init(void);                          /* servos at 90 deg, LED off, clocks running */
void servo_set(uint8_t channel, uint8_t angle); /* channel 0..7, angle 0..180 (checked by the caller) */
void led_toggle(void);
uint16_t millis16(void);
void idle_until_interrupt(void);

/* The parser actions both boards share (ctx unused). */
void board_set_all(void* ctx, const uint8_t angles[HM_SERVOS]);
void board_set_joint(void* ctx, uint8_t joint, uint8_t angle);
void board_toggle_led(void* ctx);
/* The status answer (protocol.h): 0x53, the angles, the LED, then the parser's counters. */
void board_status(uint8_t out[HM_STATUS_LENGTH], uint8_t rejected,
                  uint8_t timeouts); /* call with interrupts off: enables them and sleeps (idle) */

#endif
