// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: gait tables (T<id>.txt) and frequency tables; the first byte picks the reader.
// Any input loads or raises a hormodular::Error naming the file; a loaded table holds only numbers
// in their documented ranges and writes back to text that reads as the same table.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "hormodular/gait/tables.hpp"

using namespace hormodular;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] & 1) {
      const FrequencyTable table = parseFrequencyTable(text, "frequencies.txt");
      for (const auto& [id, f] : table.rows())
        if (!std::isfinite(f) || f < 0 || f > 10 || id < 0) std::abort();
      if (parseFrequencyTable(formatFrequencyTable(table, "f"), "again.txt").rows() != table.rows()) std::abort();
    } else {
      Diagnostics notes;
      const GaitTable table = parseGaitTable(text, "T1.txt", &notes);
      for (const auto& [key, p] : table.rows())
        if (!std::isfinite(p.amplitude) || !std::isfinite(p.offset) || !std::isfinite(p.phase) || p.amplitude < 0)
          std::abort();
      if (parseGaitTable(formatGaitTable(table, "T1"), "again.txt", nullptr).rows() != table.rows()) std::abort();
    }
  } catch (const Error& e) {
    if (e.where().file.empty()) std::abort();
  }
  return 0;
}
