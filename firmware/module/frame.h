/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Hormone frames on a module's connector link (docs/spec.md §8.5): one UART per connector, 8N1.
 *
 *   0xA5  TYPE  SOURCE  LENGTH  PAYLOAD[LENGTH]  CRC
 *
 * TYPE is the hormone (HM_FRAME_*), SOURCE the sender's connector (0..3: front, right, back,
 * left), LENGTH at most HM_FRAME_PAYLOAD_MAX, CRC the CRC-8 (polynomial 0x07, start 0) of TYPE
 * through the payload. Numbers in payloads are little-endian. A frame whose CRC, length or source
 * is wrong is dropped and counted; the reader then looks for the next 0xA5. A frame cut off by
 * silence is dropped by hm_frame_reader_timeout(). One source for the module firmware and its
 * host build (the simulator's `--program firmware`). */
#ifndef HORMODULAR_MODULE_FRAME_H
#define HORMODULAR_MODULE_FRAME_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define HM_FRAME_SYNC 0xA5
#define HM_FRAME_PAYLOAD_MAX 16
#define HM_FRAME_OVERHEAD 5 /* sync, type, source, length, crc */
#define HM_FRAME_MAX (HM_FRAME_OVERHEAD + HM_FRAME_PAYLOAD_MAX)

/* The tree protocol's hormones and the payload size each must have (the one place for both). */
#define HM_FRAME_PING 1 /* roll, pitch, yaw as quarter turns 0..3 */
#define HM_FRAME_PING_BYTES 3
#define HM_FRAME_SUBTREE 4 /* hash (8), height (2) */
#define HM_FRAME_SUBTREE_BYTES 10
#define HM_FRAME_TREE_HEAD 5 /* signature (8), sender's key (6), default-gait phase (2) */
#define HM_FRAME_TREE_HEAD_BYTES 16
#define HM_FRAME_PHASE 6 /* oscillator phase, 1/65536 turns */
#define HM_FRAME_PHASE_BYTES 2

typedef struct {
  uint8_t type;
  uint8_t source;
  uint8_t length;
  uint8_t payload[HM_FRAME_PAYLOAD_MAX];
  float arrived; /* s, the receiver's clock when its last byte came in */
} hm_frame;

typedef struct {
  uint8_t state; /* 0: waiting for sync; 1: type; 2: source; 3: length; 4: payload; 5: crc */
  uint8_t index;
  uint8_t crc;
  hm_frame frame;
} hm_frame_reader;

uint8_t hm_crc8(uint8_t crc, uint8_t byte);

/* Writes the frame into out (HM_FRAME_OVERHEAD + length bytes); returns the bytes written. */
uint8_t hm_frame_encode(const hm_frame* frame, uint8_t* out);

enum { HM_FRAME_INCOMPLETE = 0, HM_FRAME_DONE = 1, HM_FRAME_BAD = 2 };
/* Feeds one byte. HM_FRAME_DONE: reader->frame holds a whole, checked frame. HM_FRAME_BAD: a
 * frame was dropped (wrong CRC, length or source). */
uint8_t hm_frame_reader_put(hm_frame_reader* reader, uint8_t byte, float now);
/* The link went quiet: a frame begun and not finished is dropped (returns 1 when there was one). */
uint8_t hm_frame_reader_timeout(hm_frame_reader* reader);

#ifdef __cplusplus
}
#endif

#endif
