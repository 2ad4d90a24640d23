// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/registry.hpp"

#include <algorithm>
#include <sstream>

namespace hormodular {

std::string namesInWords(const std::vector<std::string>& names) {
  std::string text;
  for (size_t i = 0; i < names.size(); ++i) text += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return text;
}

std::string withArticle(const std::string& what) {
  return (!what.empty() && std::string("aeiou").find(what[0]) != std::string::npos ? "an " : "a ") + what;
}

void requireRegistrableName(const std::string& name, const std::string& what) {
  if (name.empty()) throw Error("registering " + withArticle(what) + ": its name is empty");
  if (name.find_first_of(" \t\r\n:,=") != std::string::npos)
    throw Error("registering the " + what + " \"" + name + "\": a name is one word without blanks, ':', ',' or '='");
}

std::vector<std::string> splitSpec(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

namespace {

double specNumber(const std::string& token, const NumberRule& rule, const std::string& what, const std::string& name) {
  if (token.empty()) throw Error(what + ": the " + name + " is missing (expected " + rule.describe() + ")");
  if (const std::string problem = numberProblem(token, rule); !problem.empty())
    throw Error(what + ": the " + name + " " + problem);
  return *parseNumber(token);
}

}  // namespace

std::vector<double> parseSpecNumbers(const std::vector<std::string>& fields,
                                     const std::vector<SpecParameter>& parameters, const std::string& spec,
                                     const std::string& form, const std::string& what) {
  const auto required = static_cast<size_t>(std::count_if(
      parameters.begin(), parameters.end(), [](const SpecParameter& p) { return !p.defaultValue.has_value(); }));
  if (fields.size() < required || fields.size() > parameters.size())
    throw Error(what + ": \"" + spec + "\" is not of the form " + form);
  std::vector<double> numbers;
  for (size_t i = 0; i < parameters.size(); ++i)
    numbers.push_back(i < fields.size() ? specNumber(fields[i], parameters[i].rule, what, parameters[i].name)
                                        : *parameters[i].defaultValue);
  return numbers;
}

std::string specNumbersText(const std::vector<double>& numbers, const std::vector<SpecParameter>& parameters) {
  size_t written = numbers.size();
  while (written > 0 && parameters.at(written - 1).defaultValue && !parameters[written - 1].alwaysWritten &&
         numbers[written - 1] == *parameters[written - 1].defaultValue)
    --written;
  std::string text;
  for (size_t i = 0; i < written; ++i) {
    const double value = numbers[i];
    text += (i == 0 ? "" : ":") +
            (parameters.at(i).rule.whole ? std::to_string(static_cast<long long>(value)) : formatNumber(value));
  }
  return text;
}

}  // namespace hormodular
