// SPDX-License-Identifier: GPL-3.0-or-later
// Every numeric option goes through the one number reader (files.hpp): a value that is not a decimal
// number, not finite, not whole when it must be, or outside the option's documented range is an
// error naming the option, before any work starts. The range is shown in --help.
#pragma once

#include <CLI/CLI.hpp>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "hormodular/files.hpp"

namespace hormodular::cli {

// An empty value ("--protocol ''") names nothing and is no number: an error naming the option, for
// every option and argument of the app and of every subcommand (never silently the default). Call
// after registering (the CLI does; the Python module takes typed arguments, checked by the app layer).
inline void refuseEmptyValues(CLI::App& app) {
  const CLI::Validator notEmpty(
      [](std::string& value) {
        return value.empty() ? std::string("the value is empty (give one, or leave the option out)") : std::string();
      },
      "", "not empty");
  std::vector<CLI::App*> apps{&app};
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) apps.push_back(sub);
  for (CLI::App* each : apps)
    for (CLI::Option* option : each->get_options([](CLI::Option* o) { return o->get_type_size_max() > 0; }))
      option->check(notEmpty);
}

namespace detail {
template <class T>
struct NumberTarget {
  using type = T;
};
template <class T>
struct NumberTarget<std::optional<T>> {
  using type = T;
};
}  // namespace detail

template <class T>
CLI::Option* addNumberOption(CLI::App* app, const std::string& name, T& target, const NumberRule& rule,
                             const std::string& help) {
  using Number = typename detail::NumberTarget<T>::type;
  static_assert(std::is_arithmetic_v<Number> && !std::is_same_v<Number, bool>, "a numeric option holds a number");
  if constexpr (std::is_integral_v<Number>) {
    // Every value the rule lets through must fit the target, or CLI11 would wrap or refuse it, and
    // be a whole number a double holds exactly (up to 2^53).
    constexpr double kExact = 9007199254740992.0;
    if (!rule.whole || rule.low < static_cast<double>(std::numeric_limits<Number>::min()) ||
        rule.high > static_cast<double>(std::numeric_limits<Number>::max()) || rule.low < -kExact || rule.high > kExact)
      throw std::logic_error(name + ": the range " + rule.describe() + " does not fit the option's integer type");
  }
  // The value CLI11 converts is the one checked, in plain decimal: CLI11 alone would read "010" as
  // octal, "0x10" as hexadecimal and "1e3" as no integer at all.
  CLI::Validator read(
      [rule](std::string& value) {
        std::string problem = numberProblem(value, rule);
        if (!problem.empty()) return problem;
        const double number = *parseNumber(value);
        if constexpr (std::is_integral_v<Number>)
          value = std::to_string(static_cast<long long>(number));
        else
          value = formatNumber(number);
        return std::string();
      },
      "", "number");
  return app->add_option(name, target, help + " [" + rule.describe() + "]")->transform(read);
}

}  // namespace hormodular::cli
