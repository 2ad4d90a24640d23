// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: module rule files (rule:FILE). Any input loads or raises a hormodular::Error
// naming the file; a loaded rule holds only finite weights, gives outputs in their documented
// ranges, and writes back to text that reads as the same rule, bit for bit.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "hormodular/gait/module_rule.hpp"

using namespace hormodular;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const ModuleRule rule = ModuleRule::parse(text, "rule.txt");
    for (double w : rule.parameters())
      if (!std::isfinite(w)) std::abort();
    RulePlace place;
    place.root = true;
    const RuleOutputs out = rule.evaluate(place);
    if (!(out.amplitudeDeg >= 0 && out.amplitudeDeg <= 90 && std::abs(out.offsetDeg) <= 60 &&
          std::abs(out.lagDeg) <= 180 && out.coupling >= 0 && out.coupling <= 20))
      std::abort();
    if (!(ModuleRule::parse(rule.text("again"), "again.txt") == rule)) std::abort();
  } catch (const Error& e) {
    if (e.where().file.empty()) std::abort();
  }
  return 0;
}
