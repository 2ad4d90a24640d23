// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/sim/settings.hpp"

#include <cmath>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "hormodular/error.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"
#include "util/json_input.hpp"

namespace hormodular {

namespace {

struct Field {
  const char* key;
  std::function<double&(SimulationSettings&)> number;
};

const std::vector<Field>& fields() {
  static const std::vector<Field> list = {
      {"timestep_s", [](SimulationSettings& s) -> double& { return s.timestep; }},
      {"friction", [](SimulationSettings& s) -> double& { return s.friction; }},
      {"torque_limit_nm", [](SimulationSettings& s) -> double& { return s.torqueLimit; }},
      {"speed_limit_rad_s", [](SimulationSettings& s) -> double& { return s.speedLimit; }},
      {"position_gain", [](SimulationSettings& s) -> double& { return s.positionGain; }},
      {"velocity_gain", [](SimulationSettings& s) -> double& { return s.velocityGain; }},
      {"armature_kg_m2", [](SimulationSettings& s) -> double& { return s.armature; }},
      {"contact_time_constant_s", [](SimulationSettings& s) -> double& { return s.contactTimeConstant; }},
      {"contact_damping_ratio", [](SimulationSettings& s) -> double& { return s.contactDampingRatio; }},
  };
  return list;
}

void requireRange(const char* what, double value, double low, double high, const char* unit) {
  if (!std::isfinite(value) || value < low || value > high)
    throw Error(std::string(what) + " " + formatNumber(value) + unit + " is out of range [" + formatNumber(low) + ", " +
                formatNumber(high) + "]" + unit);
}

}  // namespace

void SimulationSettings::validate() const {
  requireRange("timestep", timestep, 1e-5, 0.01, " s");
  requireRange("friction", friction, 0.0, 10.0, "");
  requireRange("torque limit", torqueLimit, 1e-3, 100.0, " N·m");
  requireRange("speed limit", speedLimit, 1e-2, 100.0, " rad/s");
  requireRange("servo position gain", positionGain, 1e-2, 1e4, " 1/s");
  requireRange("servo velocity gain", velocityGain, 1e-4, 100.0, " N·m·s/rad");
  requireRange("armature", armature, 0.0, 1.0, " kg·m²");
  requireRange("contact time constant", contactTimeConstant, 1e-4, 1.0, " s");
  requireRange("contact damping ratio", contactDampingRatio, 0.01, 100.0, "");
  if (contactTimeConstant < 2 * timestep)
    throw Error("contact time constant " + formatNumber(contactTimeConstant) +
                " s must be at least twice the timestep (" + formatNumber(timestep) +
                " s), or contacts become unstable");
  if (solverIterations < 1 || solverIterations > 10000)
    throw Error("solver iterations " + std::to_string(solverIterations) + " is out of range [1, 10000]");
}

std::optional<SimulationSettings> physicsPreset(const std::string& name) {
  if (name == "default") return SimulationSettings{};
  if (name == "round1") {
    SimulationSettings round1;
    round1.timestep = 0.002;
    round1.contactPairs = ContactPairs::Broadphase;
    round1.servoLoop = ServoLoop::Explicit;
    return round1;
  }
  return std::nullopt;
}

std::vector<std::string> physicsPresetNames() {
  return {"default", "round1"};
}

SimulationSettings withModule(SimulationSettings settings, const std::string& module) {
  settings.module = cad::simulatedModule(module);
  settings.torqueLimit = settings.module.servoTorque;
  settings.speedLimit = settings.module.servoSpeed;
  return settings;
}

const char* contactPairsName(ContactPairs pairs) {
  return pairs == ContactPairs::Broadphase ? "broadphase" : "auto";
}
const char* servoLoopName(ServoLoop loop) {
  return loop == ServoLoop::Explicit ? "explicit" : "implicit";
}

SimulationSettings readSettingsFile(const std::filesystem::path& file, SimulationSettings base) {
  const std::string text = readTextFile(file);
  const nlohmann::json json = parseJson(text, file.string());
  if (!json.is_object()) throw Error({file.string(), 0}, "a settings file holds one JSON object");
  return settingsFromJson(json, std::move(base), file.string());
}

SimulationSettings settingsFromJson(const nlohmann::json& json, SimulationSettings base, const std::string& where) {
  const SourceLocation file{where, 0};
  if (json.contains("module")) {  // first: the keys below override its servo values
    const auto& value = json.at("module");
    if (!value.is_string()) throw Error(file, "\"module\" must be a module name");
    try {
      base = withModule(base, value.get<std::string>());
    } catch (const Error& e) {
      throw Error(file, e.message());
    }
  }
  for (const auto& [key, value] : json.items()) {
    if (key == "module") continue;
    if (key == "solver_iterations") {
      if (!value.is_number_integer() || std::abs(value.get<double>()) > 1e9)  // never wrapped into an int
        throw Error(file, "\"solver_iterations\" must be a whole number in [1, 10000]");
      base.solverIterations = value.get<int>();
      continue;
    }
    if (key == "contact_pairs") {
      const std::string text = value.is_string() ? value.get<std::string>() : "";
      if (text == "broadphase")
        base.contactPairs = ContactPairs::Broadphase;
      else if (text == "auto")
        base.contactPairs = ContactPairs::Auto;
      else
        throw Error(file, "\"contact_pairs\" must be \"broadphase\" or \"auto\"");
      continue;
    }
    if (key == "servo_loop") {
      const std::string text = value.is_string() ? value.get<std::string>() : "";
      if (text == "explicit")
        base.servoLoop = ServoLoop::Explicit;
      else if (text == "implicit")
        base.servoLoop = ServoLoop::Implicit;
      else
        throw Error(file, "\"servo_loop\" must be \"explicit\" or \"implicit\"");
      continue;
    }
    bool known = false;
    for (const auto& f : fields()) {
      if (key != f.key) continue;
      if (!value.is_number()) throw Error(file, "\"" + key + "\" must be a number");
      f.number(base) = value.get<double>();
      known = true;
    }
    if (!known) {
      std::string list;
      for (const auto& f : fields()) list += std::string(list.empty() ? "" : ", ") + f.key;
      throw Error(file, "unknown setting \"" + key + "\" (known: module, " + list +
                            ", solver_iterations, contact_pairs, servo_loop)");
    }
  }
  try {
    base.validate();
  } catch (const Error& e) {
    throw Error(file, e.message());
  }
  return base;
}

std::string settingsToJson(const SimulationSettings& settings) {
  return settingsObject(settings).dump(2) + "\n";
}

nlohmann::ordered_json settingsObject(const SimulationSettings& settings) {
  nlohmann::ordered_json json;
  json["module"] = settings.module.name;
  SimulationSettings copy = settings;
  for (const auto& f : fields()) json[f.key] = f.number(copy);
  json["solver_iterations"] = settings.solverIterations;
  json["contact_pairs"] = contactPairsName(settings.contactPairs);
  json["servo_loop"] = servoLoopName(settings.servoLoop);
  return json;
}

}  // namespace hormodular
