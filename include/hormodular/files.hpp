// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace hormodular {

// Whole file as text; throws Error naming the file when it cannot be read.
std::string readTextFile(const std::filesystem::path& file);
// Writes to a temporary file beside `file`, flushes it to disk and renames it over `file`, so a
// reader sees either the old or the new content, never a torn one.
void writeFileAtomically(const std::filesystem::path& file, const std::string& content);
// Shortest text that reads back as the same double.
std::string formatNumber(double value);
// The whole token as a finite number; nullopt for anything else ("1.5x", "nan", "").
std::optional<double> parseNumber(const std::string& token);

}  // namespace hormodular
