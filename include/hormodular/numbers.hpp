// SPDX-License-Identifier: GPL-3.0-or-later
// Reading and writing numbers: the one number reader of options and files, with the rules a value
// must keep, and the shortest text that reads back as the same double.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "hormodular/error.hpp"

namespace hormodular {

// Shortest text that reads back as the same double.
std::string formatNumber(double value);
// 15840 as "15,840", for counts people read (bytes of flash).
std::string thousandsText(std::size_t n);
// The whole token as a finite number; nullopt for anything else ("1.5x", "nan", "", "1e999").
std::optional<double> parseNumber(const std::string& token);

// What a number must be: finite, in [low, high] (low excluded when lowOpen), whole when `whole`.
struct NumberRule {
  double low = -1e300;
  double high = 1e300;
  bool lowOpen = false;
  bool whole = false;
  std::string unit;  // " s", " Hz", ""

  static NumberRule positive(double high, std::string unit = "") { return {0, high, true, false, std::move(unit)}; }
  static NumberRule between(double low, double high, std::string unit = "") {
    return {low, high, false, false, std::move(unit)};
  }
  static NumberRule wholeBetween(double low, double high, std::string unit = "") {
    return {low, high, false, true, std::move(unit)};
  }
  static NumberRule anyFinite() { return {}; }
  // "a number in (0, 1e+06] s", "a whole number in [1, 100000]", "a finite number"
  std::string describe() const;
};

// The one number reader (options and files): empty when `token` is a number `rule` accepts, else
// what is wrong with it ("nan is not a finite number", "-1 is out of range: expected a number in (0, 3600] s").
std::string numberProblem(const std::string& token, const NumberRule& rule);
// Reads the number or throws Error(where, "<what>: <problem>").
double readNumber(const std::string& token, const NumberRule& rule, const SourceLocation& where,
                  const std::string& what);
// Throws Error(where, "<what>: …") when an already parsed value breaks `rule`.
void checkNumber(double value, const NumberRule& rule, const SourceLocation& where, const std::string& what);

}  // namespace hormodular
