// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: the robot file reader and validator. Any input either loads or raises a
// hormodular::Error; anything else (another exception, a crash, a sanitizer report) is a bug.
// A loaded robot's name must survive JSON (run.json, inspect --json). Built by bench/fuzz-parsers.sh.
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "hormodular/topology/robot_description.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto loaded = hormodular::parseRobotXml(text, "fuzz.xml", "/nonexistent");
    (void)nlohmann::json(loaded.robot->name()).dump();
    for (const auto& note : loaded.notes) (void)nlohmann::json(note.format()).dump();
  } catch (const hormodular::Error& e) {
    if (e.where().file != "fuzz.xml") std::abort();  // errors name the file
  }
  return 0;
}
