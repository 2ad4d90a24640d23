// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: a tree-protocol gait folder's index.txt (signature, frequency, table, robot per
// line). Any input loads or raises a hormodular::Error naming the file; a loaded index has distinct
// signatures, frequencies in range, table names inside the folder, and writes back to text that
// reads as the same index.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>

#include "hormodular/error.hpp"
#include "hormodular/hormones/gait_library.hpp"

using namespace hormodular;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto lines = parseTreeIndex(text, "index.txt");
    std::set<std::uint64_t> signatures;
    for (const auto& l : lines) {
      if (!signatures.insert(l.signature).second) std::abort();
      if (!std::isfinite(l.frequency) || l.frequency < 0 || l.frequency > 10) std::abort();
      if (l.table.empty() || l.table.find('/') != std::string::npos || l.table == "." || l.table == "..") std::abort();
    }
    const auto again = parseTreeIndex(formatTreeIndex(lines), "again.txt");
    if (again.size() != lines.size()) std::abort();
    for (size_t i = 0; i < lines.size(); ++i)
      if (again[i].signature != lines[i].signature || again[i].frequency != lines[i].frequency ||
          again[i].table != lines[i].table || again[i].robot != lines[i].robot)
        std::abort();
  } catch (const Error& e) {
    if (e.where().file != "index.txt") std::abort();
  }
  return 0;
}
