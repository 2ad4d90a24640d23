// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/local_id.hpp"

#include <cctype>
#include <optional>
#include <sstream>
#include <vector>

#include "hormodular/error.hpp"

namespace hormodular {

namespace {
constexpr std::array<std::uint32_t, kConnectorCount> kPlaceValue = {1, 17, 289, 4913};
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
    throw Error("local ID " + std::to_string(value) + " is out of range (0.." + std::to_string(kLocalIdCount - 1) +
                ")");
  return LocalId(value);
}

ConnectorLinks LocalId::links() const {
  ConnectorLinks links;
  std::uint32_t rest = value_;
  for (int i = 0; i < kConnectorCount; ++i) {
    const std::uint32_t symbol = rest % kSymbolsPerConnector;
    rest /= kSymbolsPerConnector;
    if (symbol != kFreeConnectorSymbol)
      links[i] =
          ConnectorLink{static_cast<Connector>(symbol % kConnectorCount), static_cast<int>(symbol / kConnectorCount)};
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

// The seed's IDcalculator.py syntax: "(L,90), X, (R,270), X", optionally in outer brackets, spaces
// anywhere, rotations as angles (0/90/180/270) or as codes (0..3) — one or the other throughout.
LocalId LocalId::parse(const std::string& description) {
  std::string compact;
  for (char ch : description)
    if (!std::isspace(static_cast<unsigned char>(ch))) compact += ch;
  const auto quoted = "\"" + description + "\"";
  if (compact.size() >= 2 && compact.front() == '(') {  // outer brackets: the first "(" closes at the end
    int depth = 0;
    size_t close = 0, innerCommas = 0;
    for (size_t i = 0; i < compact.size() && !close; ++i) {
      depth += compact[i] == '(' ? 1 : compact[i] == ')' ? -1 : 0;
      innerCommas += compact[i] == ',' && depth == 1;
      if (depth == 0) close = i;
    }
    if (close == compact.size() - 1 && innerCommas == kConnectorCount - 1)
      compact = compact.substr(1, compact.size() - 2);
  }
  // Split on commas that are outside parentheses.
  std::vector<std::string> entries;
  std::string current;
  int depth = 0;
  for (char ch : compact) {
    if (ch == '(') ++depth;
    if (ch == ')') --depth;
    if (depth < 0) throw Error("unbalanced parentheses in " + quoted + ": a \")\" closes nothing");
    if (depth > 1)
      throw Error("nested parentheses in " + quoted +
                  ": write each used connector as (SIDE,ROTATION), e.g. \"(L,90), X, (R,270), X\"");
    if (ch == ',' && depth == 0) {
      entries.push_back(current);
      current.clear();
    } else {
      current += ch;
    }
  }
  if (depth != 0) throw Error("unbalanced parentheses in " + quoted);
  entries.push_back(current);
  if (entries.size() != kConnectorCount)
    throw Error("expected 4 entries (front, right, back, left), got " + std::to_string(entries.size()) + " in " +
                quoted);

  struct Rotation {
    int value;
    int entry;
  };
  std::optional<Rotation> firstCode, firstAngle;  // a rotation of 1..3 / of 90..270
  ConnectorLinks links;
  for (int i = 0; i < kConnectorCount; ++i) {
    const std::string& entry = entries[static_cast<size_t>(i)];
    const std::string where = "entry " + std::to_string(i + 1) + " (" + std::string(name(static_cast<Connector>(i))) +
                              ") \"" + entry + "\": ";
    if (entry == "X" || entry == "x") continue;
    if (entry.size() < 5 || entry.front() != '(' || entry.back() != ')')
      throw Error(where + "expected X or (C,rotation) with C one of F, R, B, L");
    const std::string inner = entry.substr(1, entry.size() - 2);
    const size_t comma = inner.find(',');
    if (comma == std::string::npos) throw Error(where + "expected (C,rotation)");
    const auto remote = parseConnector(inner.substr(0, comma));
    if (!remote) throw Error(where + "unknown connector \"" + inner.substr(0, comma) + "\"");
    const std::string rotationText = inner.substr(comma + 1);
    size_t used = 0;
    int rotation = -1;
    try {
      rotation = std::stoi(rotationText, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (rotationText.empty() || used != rotationText.size())
      throw Error(where + "rotation \"" + rotationText + "\" is not a whole number");
    int quarterTurns = 0;
    if (rotation >= 1 && rotation <= 3) {
      quarterTurns = rotation;
      firstCode = firstCode.value_or(Rotation{rotation, i + 1});
    } else if (rotation == 90 || rotation == 180 || rotation == 270) {
      quarterTurns = rotation / 90;
      firstAngle = firstAngle.value_or(Rotation{rotation, i + 1});
    } else if (rotation != 0) {
      throw Error(where + "rotation " + rotationText + " is neither an angle (0, 90, 180, 270) nor a code (0..3)");
    }
    links[static_cast<size_t>(i)] = ConnectorLink{*remote, quarterTurns};
  }
  if (firstCode && firstAngle)
    throw Error("ambiguous rotations in " + quoted + ": entry " + std::to_string(firstCode->entry) + " writes " +
                std::to_string(firstCode->value) + " (a code, " + std::to_string(90 * firstCode->value) +
                " degrees?) and entry " + std::to_string(firstAngle->entry) + " writes " +
                std::to_string(firstAngle->value) +
                " (an angle): write every rotation as degrees or every one as a code");
  return fromLinks(links);
}

}  // namespace hormodular
