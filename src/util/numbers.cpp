// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/numbers.hpp"

#include <locale.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace hormodular {

namespace {

// Decimal notation only: an optional sign, digits with at most one point (a digit on at least one
// side), an optional exponent. Nothing strtod would also take: no hexadecimal, no "inf"/"nan" words,
// no spaces.
bool isDecimalNumber(std::string_view token) {
  size_t i = 0;
  auto digitsFrom = [&] {
    const size_t start = i;
    while (i < token.size() && token[i] >= '0' && token[i] <= '9') ++i;
    return i - start;
  };
  if (i < token.size() && (token[i] == '+' || token[i] == '-')) ++i;
  size_t digits = digitsFrom();
  if (i < token.size() && token[i] == '.') {
    ++i;
    digits += digitsFrom();
  }
  if (digits == 0) return false;
  if (i < token.size() && (token[i] == 'e' || token[i] == 'E')) {
    ++i;
    if (i < token.size() && (token[i] == '+' || token[i] == '-')) ++i;
    if (digitsFrom() == 0) return false;
  }
  return i == token.size();
}

// "inf", "-Infinity", "nan": words for numbers that are not finite.
bool namesANonFiniteNumber(std::string_view token) {
  if (!token.empty() && (token[0] == '+' || token[0] == '-')) token.remove_prefix(1);
  std::string lower(token);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower == "inf" || lower == "infinity" || lower == "nan";
}

// The value of a decimal token, whatever locale the process runs in; +-inf when it overflows.
double decimalValue(const std::string& token) {
  static const locale_t c = ::newlocale(LC_ALL_MASK, "C", locale_t{});
  return ::strtod_l(token.c_str(), nullptr, c);
}

}  // namespace

std::optional<double> parseNumber(const std::string& token) {
  if (!isDecimalNumber(token)) return std::nullopt;
  const double value = decimalValue(token);
  if (!std::isfinite(value)) return std::nullopt;
  return value;
}

std::string formatNumber(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string thousandsText(std::size_t n) {
  std::string digits = std::to_string(n);
  for (int i = static_cast<int>(digits.size()) - 3; i > 0; i -= 3) digits.insert(static_cast<size_t>(i), ",");
  return digits;
}

namespace {
// 600000 rather than 6e+05 in messages; exponents only for big numbers.
std::string plainNumber(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e10) return std::to_string(static_cast<long long>(v));
  return formatNumber(v);
}
}  // namespace

std::string NumberRule::describe() const {
  const bool bounded = low > -1e300 || high < 1e300;
  if (!bounded) return whole ? "a whole number" : "a finite number";
  return std::string(whole ? "a whole number" : "a number") + " in " + (lowOpen ? "(" : "[") + plainNumber(low) + ", " +
         plainNumber(high) + "]" + unit;
}

namespace {
std::string valueProblem(double value, const std::string& shown, const NumberRule& rule) {
  if (!std::isfinite(value)) return shown + " is not a finite number (expected " + rule.describe() + ")";
  if (rule.whole && value != std::floor(value))
    return shown + " is not a whole number (expected " + rule.describe() + ")";
  if (value > rule.high || value < rule.low || (rule.lowOpen && value == rule.low))
    return shown + " is out of range (expected " + rule.describe() + ")";
  return {};
}
}  // namespace

std::string numberProblem(const std::string& token, const NumberRule& rule) {
  if (token.empty()) return "the value is empty (expected " + rule.describe() + ")";
  if (namesANonFiniteNumber(token)) return token + " is not a finite number (expected " + rule.describe() + ")";
  if (!isDecimalNumber(token)) return "\"" + token + "\" is not a number (expected " + rule.describe() + ")";
  return valueProblem(decimalValue(token), token, rule);
}

double readNumber(const std::string& token, const NumberRule& rule, const SourceLocation& where,
                  const std::string& what) {
  const std::string problem = numberProblem(token, rule);
  if (!problem.empty()) throw Error(where, what + ": " + problem);
  return decimalValue(token);
}

void checkNumber(double value, const NumberRule& rule, const SourceLocation& where, const std::string& what) {
  const std::string problem = valueProblem(value, formatNumber(value), rule);
  if (!problem.empty()) throw Error(where, what + ": " + problem);
}

}  // namespace hormodular
