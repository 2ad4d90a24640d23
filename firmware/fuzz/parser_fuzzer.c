/* SPDX-License-Identifier: GPL-3.0-or-later */
/* libFuzzer target for the firmware's command parser. Each input is a byte stream; every second
 * byte advances the clock by 0..31 ms so timeouts are exercised too. Built with clang by
 * bench/fuzz-firmware.sh (10^6 inputs) and by the test suite (a short run). */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "parser.h"

static uint8_t servos[HM_SERVOS];

static void set_all(void* ctx, const uint8_t a[HM_SERVOS]) {
  (void)ctx;
  for (int i = 0; i < HM_SERVOS; ++i) {
    if (a[i] > HM_ANGLE_MAX) abort(); /* the parser must never pass a bad angle on */
    servos[i] = a[i];
  }
}
static void set_joint(void* ctx, uint8_t j, uint8_t a) {
  (void)ctx;
  if (j >= HM_SERVOS || a > HM_ANGLE_MAX) abort();
  servos[j] = a;
}
static void relay(void* ctx, const uint8_t* b, uint8_t n) {
  (void)ctx;
  if (n == 0 || n > HM_RELAY_MAX) abort();
  volatile uint8_t sink = 0;
  for (int i = 0; i < n; ++i) sink ^= b[i];
}

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const hm_actions actions = {set_all, set_joint, relay, 0, 0, 0};
  hm_parser parser;
  hm_parser_init(&parser);
  uint16_t now = 0;
  for (size_t i = 0; i + 1 < size; i += 2) {
    now = (uint16_t)(now + (data[i] & 31));
    hm_parser_feed(&parser, data[i + 1], now, &actions);
  }
  hm_parser_poll(&parser, (uint16_t)(now + 100));
  if (parser.command != 0) abort(); /* after a long pause the parser is idle again */
  return 0;
}
