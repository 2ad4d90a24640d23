// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: heightmap files of `--terrain heightmap:FILE:…`, a CSV of heights or a grey PNG
// (the first byte picks which), read from a file exactly as the option reads it. Any input loads a
// ground whose heights are all in [0, 1], or raises a hormodular::Error in our words that names the
// file.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include "hormodular/error.hpp"
#include "hormodular/sim/terrain.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const std::string stem = "/tmp/hormodular-heightmap-fuzz-" + std::to_string(::getpid());
  const std::string path = stem + (data[0] & 1 ? ".png" : ".csv");
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  try {
    const hormodular::Terrain t = hormodular::parseTerrain("heightmap:" + path + ":2:3:0.1");
    if (t.rows < 2 || t.columns < 2 || t.heights.size() != static_cast<size_t>(t.rows) * t.columns) std::abort();
    for (double h : t.heights)
      if (!(h >= 0 && h <= 1)) std::abort();
    const hormodular::HeightField f = hormodular::heightFieldOf(t);
    for (float v : f.data)
      if (!(v >= 0 && v <= 1)) std::abort();
  } catch (const hormodular::Error& e) {
    if (e.where().file != path && e.message().find(path) == std::string::npos) std::abort();
  }
  return 0;
}
