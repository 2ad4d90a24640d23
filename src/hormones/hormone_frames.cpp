// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormones/hormone_frames.hpp"

namespace hormodular {

namespace {
void putLittleEndian(hm_frame& frame, std::uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i, value >>= 8) frame.payload[frame.length++] = static_cast<std::uint8_t>(value);
}
std::uint64_t getLittleEndian(const hm_frame& frame, int offset, int bytes) {
  std::uint64_t value = 0;
  for (int i = bytes; i-- > 0;) value = (value << 8) | frame.payload[offset + i];
  return value;
}
int degreesOfCode(std::uint8_t code) {
  constexpr int kDegrees[4] = {0, 90, 180, -90};
  return kDegrees[code & 3];
}
}  // namespace

std::uint8_t quarterTurnCode(int degrees) {
  return static_cast<std::uint8_t>((((degrees / 90) % 4) + 4) % 4);
}

Orientation orientationFromCodes(std::uint8_t roll, std::uint8_t pitch, std::uint8_t yaw) {
  return orientationOf(Orientation{degreesOfCode(roll), degreesOfCode(pitch), degreesOfCode(yaw)}.rotation());
}

std::vector<std::uint8_t> encodeHormoneFrame(const Hormone& hormone) {
  hm_frame frame{};
  frame.source = static_cast<std::uint8_t>(code(hormone.source));
  if (const auto* ping = std::get_if<PingHormone>(&hormone.payload)) {
    frame.type = HM_FRAME_PING;
    const Orientation& o = ping->senderOrientation;
    for (int angle : {o.roll, o.pitch, o.yaw}) frame.payload[frame.length++] = quarterTurnCode(angle);
  } else if (const auto* subtree = std::get_if<SubtreeHormone>(&hormone.payload)) {
    frame.type = HM_FRAME_SUBTREE;
    putLittleEndian(frame, subtree->hash, 8);
    putLittleEndian(frame, subtree->height, 2);
  } else if (const auto* head = std::get_if<TreeHeadHormone>(&hormone.payload)) {
    frame.type = HM_FRAME_TREE_HEAD;
    putLittleEndian(frame, head->signature, 8);
    putLittleEndian(frame, head->senderKey, 6);
    putLittleEndian(frame, head->defaultPhase, 2);
  } else if (const auto* phase = std::get_if<PhaseHormone>(&hormone.payload)) {
    frame.type = HM_FRAME_PHASE;
    putLittleEndian(frame, phase->phase, 2);
  } else {
    return {};
  }
  std::vector<std::uint8_t> bytes(HM_FRAME_MAX);
  bytes.resize(hm_frame_encode(&frame, bytes.data()));
  return bytes;
}

std::optional<Hormone> decodeHormoneFrame(const hm_frame& frame) {
  const auto source = connectorFromCode(frame.source);
  if (!source) return std::nullopt;
  Hormone hormone{*source, PingHormone{}};
  hormone.arrivedAt = frame.arrived;
  if (frame.type == HM_FRAME_PING && frame.length == HM_FRAME_PING_BYTES) {
    if (frame.payload[0] > 3 || frame.payload[1] > 3 || frame.payload[2] > 3) return std::nullopt;
    hormone.payload = PingHormone{orientationFromCodes(frame.payload[0], frame.payload[1], frame.payload[2])};
  } else if (frame.type == HM_FRAME_SUBTREE && frame.length == HM_FRAME_SUBTREE_BYTES) {
    hormone.payload =
        SubtreeHormone{getLittleEndian(frame, 0, 8), static_cast<std::uint16_t>(getLittleEndian(frame, 8, 2))};
  } else if (frame.type == HM_FRAME_TREE_HEAD && frame.length == HM_FRAME_TREE_HEAD_BYTES) {
    hormone.payload = TreeHeadHormone{getLittleEndian(frame, 0, 8), getLittleEndian(frame, 8, 6),
                                      static_cast<std::uint16_t>(getLittleEndian(frame, 14, 2))};
  } else if (frame.type == HM_FRAME_PHASE && frame.length == HM_FRAME_PHASE_BYTES) {
    hormone.payload = PhaseHormone{static_cast<std::uint16_t>(getLittleEndian(frame, 0, 2))};
  } else {
    return std::nullopt;
  }
  return hormone;
}

}  // namespace hormodular
