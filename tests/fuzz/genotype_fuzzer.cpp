// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: genotype files (one "A O Phi" line per module, then f); the first byte picks
// range checks on or off (the seed's normalised genotypes). Any input loads or raises a
// hormodular::Error naming the file; a checked genotype's numbers are in their documented ranges.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "hormodular/gait/genotype.hpp"

using namespace hormodular;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool checkRanges = data[0] & 1;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    Diagnostics notes;
    const Genotype g = parseGenotype(text, "fuzz.genotype", -1, &notes, checkRanges);
    if (!std::isfinite(g.frequency) || (checkRanges && (g.frequency < 0 || g.frequency > 10))) std::abort();
    for (const auto& p : g.modules)
      if (!std::isfinite(p.amplitude) || !std::isfinite(p.offset) || !std::isfinite(p.phase) ||
          (checkRanges && p.amplitude < 0))
        std::abort();
    if (checkRanges && parseGenotype(formatGenotype(g), "again", -1, nullptr) != g) std::abort();
  } catch (const Error& e) {
    if (e.where().file != "fuzz.genotype") std::abort();
  }
  return 0;
}
