// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: a tree-protocol gait folder's index.txt (signature, frequency, table, robot per
// line), read as `--gaits DIR` reads it: written into a folder that also holds one valid table,
// a.txt. Any input loads or raises a hormodular::Error naming a file of that folder; a loaded
// library has a table and a frequency in range for every configuration.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "hormodular/error.hpp"
#include "hormodular/hormones/gait_library.hpp"

using namespace hormodular;
namespace fs = std::filesystem;

namespace {

const fs::path& folder() {
  static const fs::path made = [] {
    const fs::path f = fs::temp_directory_path() / ("hormodular-fuzz-index-" + std::to_string(::getpid()));
    fs::create_directories(f);
    std::ofstream(f / "a.txt") << "# rows: 2\n0 30 0 0\n1 20 -10 90\n";
    std::atexit([] { fs::remove_all(folder()); });
    return f;
  }();
  return made;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fs::path& dir = folder();
  {
    std::ofstream index(dir / kTreeIndexFile, std::ios::binary | std::ios::trunc);
    index.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const GaitLibrary library = readGaitLibrary(dir, {}, nullptr);
    if (library.protocol != Protocol::Tree || library.tables.empty()) std::abort();
    for (const auto& [signature, table] : library.tables) {
      const auto f = library.frequencies.find(signature);
      if (!f || !std::isfinite(*f) || *f < 0 || *f > 10) std::abort();
      if (library.tableSources.at(signature).parent_path() != dir) std::abort();  // never outside the folder
    }
  } catch (const Error& e) {
    if (e.where().file.rfind(dir.string(), 0) != 0) std::abort();
  }
  return 0;
}
