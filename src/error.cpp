// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/error.hpp"

namespace hormodular {

std::string formatLocated(const SourceLocation& where, const std::string& message) {
  if (where.file.empty()) return message;
  if (where.line <= 0) return where.file + ": " + message;
  return where.file + ":" + std::to_string(where.line) + ": " + message;
}

Error::Error(std::string message) : Error(SourceLocation{}, std::move(message)) {}

Error::Error(SourceLocation where, std::string message)
    : std::runtime_error(formatLocated(where, message)), where_(std::move(where)), message_(std::move(message)) {}

std::string Diagnostic::format() const {
  const char* label = severity == Severity::Warning ? "warning: " : "note: ";
  return label + formatLocated(where, message);
}

}  // namespace hormodular
