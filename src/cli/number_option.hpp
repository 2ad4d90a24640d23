// SPDX-License-Identifier: GPL-3.0-or-later
// Every numeric option goes through the one number reader (numbers.hpp): a value that is not a decimal
// number, not finite, not whole when it must be, or outside the option's documented range is an
// error naming the option, before any work starts. The range is shown in --help.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular::cli {

inline std::string emptyValueProblem() {
  return "the value is empty (give one, or leave the option out)";
}

// The app and every subcommand in it, at any depth (`study report`).
inline std::vector<CLI::App*> appAndSubcommands(CLI::App& app) {
  std::vector<CLI::App*> apps{&app};
  for (size_t i = 0; i < apps.size(); ++i)
    for (CLI::App* sub : apps[i]->get_subcommands([](CLI::App*) { return true; })) apps.push_back(sub);
  return apps;
}

// An empty value ("--protocol ''") names nothing and is no number: an error naming the option, for
// every option and argument of the app and of every subcommand (never silently the default). A flag
// given twice ("--json --json") is a mistake, said like an option given twice. Call after
// registering (the CLI does; the Python module takes typed arguments, checked by the app layer).
inline void applyOptionRules(CLI::App& app) {
  const CLI::Validator notEmpty([](std::string& value) { return value.empty() ? emptyValueProblem() : std::string(); },
                                "", "not empty");
  for (CLI::App* each : appAndSubcommands(app))
    for (CLI::Option* option : each->get_options([](CLI::Option*) { return true; })) {
      if (option->get_expected_max() > 0)  // an option that takes values (a flag takes none)
        option->check(notEmpty);
      else if (option != each->get_help_ptr() && option != each->get_help_all_ptr() &&
               option != each->get_version_ptr())
        option->multi_option_policy(CLI::MultiOptionPolicy::Throw);
    }
}

// The paths an option names, checked in our words before any work starts ("--gaits: gaits/x does not
// exist", "... is a file, not a folder"); an empty value is "the value is empty", not a missing file.
enum class PathKind { File, Folder, Any };

inline std::string pathProblem(const std::string& value, PathKind kind) {
  if (value.empty()) return emptyValueProblem();
  std::error_code ec;
  const auto status = std::filesystem::status(value, ec);
  if (ec || !std::filesystem::exists(status)) {
    std::error_code linkEc;
    if (std::filesystem::is_symlink(std::filesystem::symlink_status(value, linkEc)))
      return value + " is a link to something that does not exist";
    return value + " does not exist";
  }
  if (kind == PathKind::File && std::filesystem::is_directory(status)) return value + " is a folder, not a file";
  if (kind == PathKind::Folder && !std::filesystem::is_directory(status)) return value + " is a file, not a folder";
  return "";
}

inline CLI::Validator existingFile() {
  return CLI::Validator([](std::string& value) { return pathProblem(value, PathKind::File); }, "FILE");
}
inline CLI::Validator existingFolder() {
  return CLI::Validator([](std::string& value) { return pathProblem(value, PathKind::Folder); }, "DIR");
}
inline CLI::Validator existingPath() {
  return CLI::Validator([](std::string& value) { return pathProblem(value, PathKind::Any); }, "PATH");
}

// One of a fixed list of words ("--format: jpg is not one of png, svg").
inline CLI::Validator oneOf(std::vector<std::string> words) {
  std::string list;
  for (const auto& w : words) list += (list.empty() ? "" : ", ") + w;
  return CLI::Validator(
      [words, list](std::string& value) {
        if (value.empty()) return emptyValueProblem();
        for (const auto& w : words)
          if (value == w) return std::string();
        return value + " is not one of " + list;
      },
      "{" + list + "}");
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
