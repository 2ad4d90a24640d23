// SPDX-License-Identifier: GPL-3.0-or-later
// A module rule with hidden units and weights drawn from a seed, for the tests that run the rule in
// the module firmware against the C++ program (tests/hormones/, tests/board/).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

#include "hormodular/gait/module_rule.hpp"
#include "hormodular/portable_random.hpp"

namespace hormodular::testing {

// Every weight uniform in [-scale, scale).
inline ModuleRule randomRule(int hidden, std::uint64_t seed, double scale = 1.0) {
  PortableRandom random(seed);
  std::vector<double> parameters(static_cast<size_t>(ModuleRule::parameterCount(hidden)));
  for (double& p : parameters) p = scale * (2.0 * static_cast<double>(random.next() >> 11) / 9007199254740992.0 - 1.0);
  return ModuleRule::fromParameters(hidden, parameters);
}

// The rule as a rule file, for `--gait-model rule:FILE`.
inline std::filesystem::path writeRule(const ModuleRule& rule, const std::filesystem::path& file) {
  std::ofstream(file) << rule.text("a rule of random weights, for a test");
  return file;
}

}  // namespace hormodular::testing
