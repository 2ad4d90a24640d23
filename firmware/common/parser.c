/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "parser.h"

void hm_parser_init(hm_parser* p) {
  uint8_t* raw = (uint8_t*)p;
  for (unsigned i = 0; i < sizeof *p; ++i) raw[i] = 0;
}

static void reset(hm_parser* p) {
  p->command = 0;
  p->expected = 0;
  p->length = 0;
  p->discarding = 0;
}

static void execute(hm_parser* p, const hm_actions* a) {
  switch (p->command) {
    case HM_CMD_SET_ALL:
      for (uint8_t i = 0; i < HM_SERVOS; ++i)
        if (p->data[i] > HM_ANGLE_MAX) {
          ++p->rejected;
          return;
        }
      if (a->set_all) a->set_all(a->ctx, p->data);
      return;
    case HM_CMD_SET_JOINT:
      if (p->data[0] >= HM_SERVOS || p->data[1] > HM_ANGLE_MAX) {
        ++p->rejected;
        return;
      }
      if (a->set_joint) a->set_joint(a->ctx, p->data[0], p->data[1]);
      return;
    case HM_CMD_RELAY:
      if (a->relay) a->relay(a->ctx, p->data + 1, p->data[0]);
      return;
    default:
      return;
  }
}

void hm_parser_feed(hm_parser* p, uint8_t byte, uint16_t now_ms, const hm_actions* a) {
  hm_parser_poll(p, now_ms);
  if (p->command == 0) {
    if (byte < HM_CMD_FIRST || byte > HM_CMD_LAST) return; /* not a command byte: resynchronise */
    switch (byte) {
      case HM_CMD_SET_ALL:
        p->expected = HM_SERVOS;
        break;
      case HM_CMD_SET_JOINT:
        p->expected = 2;
        break;
      case HM_CMD_RELAY:
        p->expected = 1;
        break; /* the count, then the payload */
      case HM_CMD_TOGGLE_LED:
        if (a->toggle_led) a->toggle_led(a->ctx);
        return;
      case HM_CMD_STATUS:
        if (a->status) a->status(a->ctx);
        return;
      default:
        ++p->rejected;
        return; /* a command byte we do not know */
    }
    p->command = byte;
    p->length = 0;
    p->last_ms = now_ms;
    return;
  }
  p->last_ms = now_ms;
  if (p->discarding) {
    if (--p->expected == 0) reset(p);
    return;
  }
  p->data[p->length++] = byte;
  if (p->command == HM_CMD_RELAY && p->length == 1) {
    if (byte == 0 || byte > HM_RELAY_MAX) {
      ++p->rejected;
      if (byte == 0) {
        reset(p);
      } else {
        p->discarding = 1; /* skip the payload so its bytes are not taken for commands */
        p->expected = byte;
      }
      return;
    }
    p->expected = byte;
    return;
  }
  if (--p->expected == 0) {
    execute(p, a);
    reset(p);
  }
}

void hm_parser_poll(hm_parser* p, uint16_t now_ms) {
  if (p->command != 0 && (uint16_t)(now_ms - p->last_ms) > HM_TIMEOUT_MS) {
    ++p->timeouts;
    reset(p);
  }
}
