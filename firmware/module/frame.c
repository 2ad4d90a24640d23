/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "frame.h"

uint8_t hm_crc8(uint8_t crc, uint8_t byte) {
  crc ^= byte;
  for (uint8_t bit = 0; bit < 8; ++bit) crc = (uint8_t)((crc & 0x80) ? (crc << 1) ^ 0x07 : crc << 1);
  return crc;
}

uint8_t hm_frame_encode(const hm_frame* frame, uint8_t* out) {
  uint8_t n = 0;
  uint8_t crc = 0;
  out[n++] = HM_FRAME_SYNC;
  out[n++] = frame->type;
  out[n++] = frame->source;
  out[n++] = frame->length;
  crc = hm_crc8(hm_crc8(hm_crc8(crc, frame->type), frame->source), frame->length);
  for (uint8_t i = 0; i < frame->length; ++i) {
    out[n++] = frame->payload[i];
    crc = hm_crc8(crc, frame->payload[i]);
  }
  out[n++] = crc;
  return n;
}

uint8_t hm_frame_reader_put(hm_frame_reader* r, uint8_t byte, float now) {
  switch (r->state) {
    case 0:
      if (byte == HM_FRAME_SYNC) {
        r->state = 1;
        r->crc = 0;
      }
      return HM_FRAME_INCOMPLETE;
    case 1:
      r->frame.type = byte;
      r->crc = hm_crc8(r->crc, byte);
      r->state = 2;
      return HM_FRAME_INCOMPLETE;
    case 2:
      r->frame.source = byte;
      r->crc = hm_crc8(r->crc, byte);
      if (byte > 3) {
        r->state = 0;
        return HM_FRAME_BAD;
      }
      r->state = 3;
      return HM_FRAME_INCOMPLETE;
    case 3:
      r->frame.length = byte;
      r->crc = hm_crc8(r->crc, byte);
      if (byte > HM_FRAME_PAYLOAD_MAX) {
        r->state = 0;
        return HM_FRAME_BAD;
      }
      r->index = 0;
      r->state = byte ? 4 : 5;
      return HM_FRAME_INCOMPLETE;
    case 4:
      r->frame.payload[r->index++] = byte;
      r->crc = hm_crc8(r->crc, byte);
      if (r->index == r->frame.length) r->state = 5;
      return HM_FRAME_INCOMPLETE;
    default:
      r->state = 0;
      if (byte != r->crc) return HM_FRAME_BAD;
      r->frame.arrived = now;
      return HM_FRAME_DONE;
  }
}

uint8_t hm_frame_reader_timeout(hm_frame_reader* r) {
  const uint8_t begun = r->state != 0;
  r->state = 0;
  return begun;
}
