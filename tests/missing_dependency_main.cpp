// SPDX-License-Identifier: GPL-3.0-or-later
// The ctest entry of a test this build could not make (a tool or library ./run deps installs is
// missing): "skipped: REASON" for ctest's SKIP_REGULAR_EXPRESSION, or with HORMODULAR_REQUIRE_ALL=1
// an error naming REASON and a failing exit (tests/required_tools.hpp).
#include <iostream>

#include "required_tools.hpp"

int main(int argc, char** argv) {
  const std::string reason = argc > 1 ? argv[1] : "a tool is missing";
  if (hormodular::testing::everyTestMustRun()) {
    std::cout << "error: " << hormodular::testing::requiredButMissingText(reason) << "\n";
    return 1;
  }
  std::cout << "skipped: " << reason << "\n";
  return 0;
}
