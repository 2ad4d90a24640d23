// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/local_id.hpp"

#include <cctype>
#include <sstream>
#include <vector>

#include "hormodular/error.hpp"

namespace hormodular {

namespace {
constexpr std::array<std::uint32_t, kConnectorCount> kPlaceValue = {1, 17, 289, 4913};

std::string trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}
}  // namespace

LocalId LocalId::fromLinks(const ConnectorLinks& links) {
  std::uint32_t value = 0;
  for (int i = 0; i < kConnectorCount; ++i) {
    std::uint32_t symbol = kFreeConnectorSymbol;
    if (links[i]) {
      if (links[i]->rotation < 0 || links[i]->rotation >= kRotationCount)
        throw Error("rotation " + std::to_string(links[i]->rotation) + " is not in 0..3");
      symbol = static_cast<std::uint32_t>(code(links[i]->remote) + kConnectorCount * links[i]->rotation);
    }
    value += symbol * kPlaceValue[i];
  }
  return LocalId(value);
}

LocalId LocalId::fromValue(std::uint32_t value) {
  if (value >= kLocalIdCount)
    throw Error("local ID " + std::to_string(value) + " is out of range (0.." +
                std::to_string(kLocalIdCount - 1) + ")");
  return LocalId(value);
}

ConnectorLinks LocalId::links() const {
  ConnectorLinks links;
  std::uint32_t rest = value_;
  for (int i = 0; i < kConnectorCount; ++i) {
    const std::uint32_t symbol = rest % kSymbolsPerConnector;
    rest /= kSymbolsPerConnector;
    if (symbol != kFreeConnectorSymbol)
      links[i] = ConnectorLink{static_cast<Connector>(symbol % kConnectorCount),
                               static_cast<int>(symbol / kConnectorCount)};
  }
  return links;
}

int LocalId::usedConnectors() const {
  int used = 0;
  for (const auto& link : links()) used += link.has_value();
  return used;
}

std::string LocalId::describe() const {
  std::ostringstream out;
  const ConnectorLinks l = links();
  for (int i = 0; i < kConnectorCount; ++i) {
    if (i) out << ", ";
    if (l[i])
      out << '(' << letter(l[i]->remote) << ',' << 90 * l[i]->rotation << ')';
    else
      out << 'X';
  }
  return out.str();
}

LocalId LocalId::parse(const std::string& description) {
  // Split on commas that are outside parentheses.
  std::vector<std::string> entries;
  std::string current;
  int depth = 0;
  for (char ch : description) {
    if (ch == '(') ++depth;
    if (ch == ')') --depth;
    if (depth < 0 || depth > 1) throw Error("unbalanced parentheses in \"" + description + "\"");
    if (ch == ',' && depth == 0) {
      entries.push_back(trim(current));
      current.clear();
    } else {
      current += ch;
    }
  }
  if (depth != 0) throw Error("unbalanced parentheses in \"" + description + "\"");
  entries.push_back(trim(current));
  if (entries.size() != kConnectorCount)
    throw Error("expected 4 entries (front, right, back, left), got " + std::to_string(entries.size()) +
                " in \"" + description + "\"");

  ConnectorLinks links;
  for (int i = 0; i < kConnectorCount; ++i) {
    const std::string& entry = entries[i];
    const std::string where = "entry " + std::to_string(i + 1) + " (" +
                              std::string(name(static_cast<Connector>(i))) + ") \"" + entry + "\": ";
    if (entry == "X" || entry == "x") continue;
    if (entry.size() < 5 || entry.front() != '(' || entry.back() != ')')
      throw Error(where + "expected X or (C,angle) with C one of F, R, B, L");
    const std::string inner = entry.substr(1, entry.size() - 2);
    const size_t comma = inner.find(',');
    if (comma == std::string::npos) throw Error(where + "expected (C,angle)");
    const auto remote = parseConnector(trim(inner.substr(0, comma)));
    if (!remote) throw Error(where + "unknown connector \"" + trim(inner.substr(0, comma)) + "\"");
    const std::string angleText = trim(inner.substr(comma + 1));
    size_t used = 0;
    int angle = 0;
    try {
      angle = std::stoi(angleText, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (angleText.empty() || used != angleText.size())
      throw Error(where + "angle \"" + angleText + "\" is not a whole number of degrees");
    if (angle % 90 != 0 || angle < 0 || angle >= 360)
      throw Error(where + "angle " + angleText + " must be 0, 90, 180 or 270");
    links[i] = ConnectorLink{*remote, angle / 90};
  }
  return fromLinks(links);
}

}  // namespace hormodular
