// SPDX-License-Identifier: GPL-3.0-or-later
// The module's local ID: the one place that holds the 17^4 formula (docs/spec.md §3.3, thesis eq. 5.1).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "hormodular/topology/connector.hpp"

namespace hormodular {

// What one local connector is bolted to.
struct ConnectorLink {
  Connector remote = Connector::Front;
  int rotation = 0;  // 0..3 quarter turns
  bool operator==(const ConnectorLink&) const = default;
};

// Indexed by code(Connector): front, right, back, left. nullopt = free connector.
using ConnectorLinks = std::array<std::optional<ConnectorLink>, kConnectorCount>;

inline constexpr std::uint32_t kSymbolsPerConnector = 17;  // 4 remote connectors x 4 rotations + free
inline constexpr std::uint32_t kFreeConnectorSymbol = 16;
inline constexpr std::uint32_t kLocalIdCount = 83521;  // 17^4: every local ID is below this

class LocalId {
 public:
  static LocalId fromLinks(const ConnectorLinks& links);
  // Throws Error when value >= 17^4.
  static LocalId fromValue(std::uint32_t value);

  std::uint32_t value() const { return value_; }
  ConnectorLinks links() const;
  int usedConnectors() const;

  // The seed's IDcalculator notation: "(L,90), X, (R,270), X" (front, right, back, left).
  std::string describe() const;
  // Parses that notation; throws Error naming the entry that is wrong.
  static LocalId parse(const std::string& description);

  bool operator==(const LocalId&) const = default;

 private:
  explicit LocalId(std::uint32_t value) : value_(value) {}
  std::uint32_t value_ = 0;
};

}  // namespace hormodular
