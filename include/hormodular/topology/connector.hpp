// SPDX-License-Identifier: GPL-3.0-or-later
// The one place that defines the connectors of a module and their codes (docs/spec.md §2).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace hormodular {

enum class Connector : std::uint8_t { Front = 0, Right = 1, Back = 2, Left = 3 };

inline constexpr int kConnectorCount = 4;
inline constexpr std::array<Connector, kConnectorCount> kAllConnectors = {Connector::Front, Connector::Right,
                                                                          Connector::Back, Connector::Left};

constexpr int code(Connector c) {
  return static_cast<int>(c);
}
std::optional<Connector> connectorFromCode(int code);

// "front", "right", "back", "left".
std::string_view name(Connector c);
// One letter: F, R, B, L.
char letter(Connector c);
// Accepts the names in any case ("Back", "FRONT") and single letters (F/R/B/L).
std::optional<Connector> parseConnector(std::string_view text);

// Number of quarter turns of the mating rotation (0..3).
inline constexpr int kRotationCount = 4;

}  // namespace hormodular
