// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: the seed's normalised gene vectors (genotype-to-table --normalized): numbers
// separated by spaces, commas, semicolons or newlines, optionally as Octave's `v = [ … ];`. The
// first byte picks the module count (1..16). Any input gives exactly 3 × modules + 1 finite genes
// or raises a hormodular::Error naming the file.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "hormodular/gait/genotype.hpp"

using namespace hormodular;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int modules = 1 + data[0] % 16;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    const Genotype g = parseGeneVector(text, "fuzz.txt", modules);
    if (static_cast<int>(g.modules.size()) != modules || !std::isfinite(g.frequency)) std::abort();
    for (const auto& p : g.modules)
      if (!std::isfinite(p.amplitude) || !std::isfinite(p.offset) || !std::isfinite(p.phase)) std::abort();
  } catch (const Error& e) {
    if (e.where().file != "fuzz.txt") std::abort();
  }
  return 0;
}
