/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The board's command parser: bytes in, actions out. Plain C with no hardware access, so the same
 * code runs on the ATmega328P, in host unit tests and under libFuzzer. */
#ifndef HORMODULAR_FIRMWARE_PARSER_H
#define HORMODULAR_FIRMWARE_PARSER_H

#include <stdint.h>

#include "protocol.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  void (*set_all)(void* ctx, const uint8_t angles[HM_SERVOS]);
  void (*set_joint)(void* ctx, uint8_t joint, uint8_t angle);
  void (*relay)(void* ctx, const uint8_t* bytes, uint8_t count);
  void (*toggle_led)(void* ctx);
  void (*status)(void* ctx);
  void* ctx;
} hm_actions;

typedef struct {
  uint8_t command;    /* command being read, 0 when idle */
  uint8_t expected;   /* bytes still expected for it */
  uint8_t length;     /* bytes stored in data */
  uint8_t discarding; /* skipping an oversized relay payload */
  uint8_t data[HM_RELAY_MAX + 1];
  uint16_t last_ms; /* time of the last byte of the current command */
  uint8_t rejected; /* commands refused (bad joint, bad angle, oversized relay, unknown) */
  uint8_t timeouts; /* commands dropped because they were cut short */
} hm_parser;

void hm_parser_init(hm_parser* p);
/* One received byte at time now_ms (a free-running millisecond counter that may wrap). */
void hm_parser_feed(hm_parser* p, uint8_t byte, uint16_t now_ms, const hm_actions* actions);
/* Called now and then: drops a command whose bytes stopped coming. */
void hm_parser_poll(hm_parser* p, uint16_t now_ms);

#ifdef __cplusplus
}
#endif

#endif
