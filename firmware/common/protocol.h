/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The serial protocol between the PC and the control board (docs/spec.md §8), shared by the
 * firmware, the host's serial backend and the tests: the one place for its bytes. */
#ifndef HORMODULAR_FIRMWARE_PROTOCOL_H
#define HORMODULAR_FIRMWARE_PROTOCOL_H

#define HM_BAUD 57600UL
#define HM_SERVOS 8        /* servos per board */
#define HM_ANGLE_MAX 180   /* servo angles are 0..180 degrees */
#define HM_ANGLE_START 90  /* every servo starts centred */
#define HM_SLAVE_ADDRESS 2 /* I2C address of the second board */
#define HM_RELAY_MAX 16    /* most bytes one 0x52 relay may carry */
#define HM_TIMEOUT_MS 20   /* a command not complete this long after its last byte is dropped */

#define HM_CMD_FIRST 0x50
#define HM_CMD_LAST 0x5F
#define HM_CMD_SET_ALL 0x50   /* 0x50 a0 .. a7 */
#define HM_CMD_SET_JOINT 0x51 /* 0x51 j a */
#define HM_CMD_RELAY 0x52     /* 0x52 n b1 .. bn: to the second board over I2C */
#define HM_CMD_STATUS 0x53    /* answers HM_STATUS_LENGTH bytes, see below */
#define HM_CMD_TOGGLE_LED 0x5F

/* Status answer: 0x53, the 8 current angles, the LED (0/1), the number of rejected commands
 * (mod 256), the number of timed-out commands (mod 256). */
#define HM_STATUS_LENGTH 12

#define HM_BANNER "Ok!"

/* The Arduino Servo library's mapping the seed's firmware relied on: 0 deg -> 544 us, 180 -> 2400 us. */
#define HM_PULSE_MIN_US 544
#define HM_PULSE_MAX_US 2400
#define HM_FRAME_US 20000UL

static inline unsigned hm_pulse_us(unsigned char angle) {
  return HM_PULSE_MIN_US + (unsigned)((unsigned long)angle * (HM_PULSE_MAX_US - HM_PULSE_MIN_US) / HM_ANGLE_MAX);
}

#endif
