// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/connector.hpp"

#include <algorithm>
#include <cctype>
#include <string>

namespace hormodular {

namespace {
constexpr std::array<std::string_view, kConnectorCount> kNames = {"front", "right", "back", "left"};
constexpr std::array<char, kConnectorCount> kLetters = {'F', 'R', 'B', 'L'};
}  // namespace

std::optional<Connector> connectorFromCode(int value) {
  if (value < 0 || value >= kConnectorCount) return std::nullopt;
  return static_cast<Connector>(value);
}

std::string_view name(Connector c) {
  return kNames[code(c)];
}
char letter(Connector c) {
  return kLetters[code(c)];
}

std::optional<Connector> parseConnector(std::string_view text) {
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  for (Connector c : kAllConnectors) {
    if (lower == name(c)) return c;
    if (lower.size() == 1 && std::toupper(static_cast<unsigned char>(lower[0])) == letter(c)) return c;
  }
  return std::nullopt;
}

}  // namespace hormodular
