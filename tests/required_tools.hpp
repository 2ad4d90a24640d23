// SPDX-License-Identifier: GPL-3.0-or-later
// When a test may skip: a tool or library that `./run deps` installs is missing here. Then it says
// so and skips, unless HORMODULAR_REQUIRE_ALL=1 (CI's .ci/run sets it: there `./run deps` installed
// everything, so a missing tool is a broken install and a skip would hide a failure); then it fails,
// naming what is missing. One rule for the gtest skips (SKIP_UNLESS_REQUIRED) and for the ctest
// entries of tests that could not be built (tests/missing_dependency_main.cpp).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>

namespace hormodular::testing {

inline constexpr const char* kRequireAllVariable = "HORMODULAR_REQUIRE_ALL";

inline bool everyTestMustRun() {
  const char* value = std::getenv(kRequireAllVariable);
  return value != nullptr && std::string(value) == "1";
}

// The failure's text for a test that cannot run for `reason` where every test must.
inline std::string requiredButMissingText(const std::string& reason) {
  return reason + " (" + kRequireAllVariable + "=1: every test must run here)";
}

// Whether `program` is on PATH (a POSIX shell's `command -v`).
inline bool onPath(const std::string& program) {
  return std::system(("command -v " + program + " > /dev/null 2>&1").c_str()) == 0;
}

// For a check a test can only make with a tool (admesh, gnuplot): true when `program` is on PATH;
// otherwise false with a note in the test's output, or a failure when HORMODULAR_REQUIRE_ALL=1.
inline bool toolForCheck(const std::string& program, const std::string& check) {
  if (onPath(program)) return true;
  const std::string missing = program + " is not installed: " + check + " not checked";
  if (everyTestMustRun())
    ADD_FAILURE() << requiredButMissingText(missing);
  else
    std::cout << "note: " << missing << "\n";
  return false;
}

}  // namespace hormodular::testing

// In a test body or SetUp: skips the test with `reason` (anything `<<` takes), or fails it when
// HORMODULAR_REQUIRE_ALL=1. A macro, as GTEST_SKIP and FAIL are: both return from the caller.
#define SKIP_UNLESS_REQUIRED(reason)                                               \
  do {                                                                             \
    ::std::ostringstream skip_reason_;                                             \
    skip_reason_ << reason;                                                        \
    if (::hormodular::testing::everyTestMustRun())                                 \
      FAIL() << ::hormodular::testing::requiredButMissingText(skip_reason_.str()); \
    else                                                                           \
      GTEST_SKIP() << skip_reason_.str();                                          \
  } while (false)
