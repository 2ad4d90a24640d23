// SPDX-License-Identifier: GPL-3.0-or-later
// Settings: Python's Settings as a dict of the settings file's keys, plus "physics" (a preset).
#include "python/core.hpp"

namespace hormodular::python {

SimulationSettings settingsOf(py::handle settings) {
  if (settings.is_none()) return SimulationSettings{};
  const auto dict = settings.cast<py::dict>();
  std::string physics = "default";
  std::optional<std::string> terrain;
  nlohmann::json object = nlohmann::json::object();
  for (const auto& [key, value] : dict) {
    const auto name = key.cast<std::string>();
    if (value.is_none()) continue;
    if (name == "physics")
      physics = value.cast<std::string>();
    else if (name == "terrain")
      terrain = value.cast<std::string>();
    else
      object[name] = toJson(value, "settings." + name);
  }
  app::SettingsRequest request;
  request.physics = physics;
  SimulationSettings base = request.resolve();
  SimulationSettings resolved = settingsFromJson(object, base, "settings");
  if (terrain) resolved.terrain = parseTerrain(*terrain, "terrain");
  return resolved;
}

namespace {

py::object settingsDict(const std::string& physics) {
  const auto preset = physicsPreset(physics);
  if (!preset) throw py::value_error("physics: \"" + physics + "\" is not a preset");
  return toPython(settingsObject(*preset));
}

}  // namespace

void bindSettings(py::module_& m) {
  m.def("default_settings", &settingsDict, "physics"_a = "default");
  m.def("check_settings", [](py::handle settings) { settingsOf(settings); });
}

}  // namespace hormodular::python
