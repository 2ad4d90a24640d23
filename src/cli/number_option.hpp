// SPDX-License-Identifier: GPL-3.0-or-later
// Every numeric option goes through the one number reader (files.hpp): a value that is not finite,
// not whole when it must be, or outside the option's documented range is an error naming the option,
// before any work starts. The range is shown in --help.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "hormodular/files.hpp"

namespace hormodular::cli {

template <class T>
CLI::Option* addNumberOption(CLI::App* app, const std::string& name, T& target, const NumberRule& rule,
                             const std::string& help) {
  CLI::Validator check([rule](std::string& value) { return numberProblem(value, rule); }, "", "number");
  return app->add_option(name, target, help + " [" + rule.describe() + "]")->check(check);
}

}  // namespace hormodular::cli
