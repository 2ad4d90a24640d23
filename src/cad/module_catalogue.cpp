// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/cad/module_catalogue.hpp"

#include <cmath>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>

#include "hormodular/error.hpp"
#include "util/json_input.hpp"

namespace hormodular::cad {

const std::string& builtinModulesFile();

namespace {

using nlohmann::json;

constexpr const char* kOrigin = "built-in hardware/modules.json";

// mm -> m, to 0.1 mm: the simulation models the printed module to a tenth of a millimetre (a
// printer's tolerance), which also keeps the S3003 box at the 82.6 mm of docs/spec.md §2.
double tenthOfMillimetre(double mm) {
  return std::round(mm * 10) / 10000.0;
}

double number(const json& entry, const std::string& name, const char* key) {
  if (!entry.contains(key) || !entry.at(key).is_number() || !(entry.at(key).get<double>() > 0))
    throw Error({kOrigin, 0}, "module \"" + name + "\": \"" + key + "\" must be a positive number");
  return entry.at(key).get<double>();
}

std::string text(const json& entry, const std::string& name, const char* key) {
  if (!entry.contains(key) || !entry.at(key).is_string())
    throw Error({kOrigin, 0}, "module \"" + name + "\": \"" + key + "\" must be a string");
  return entry.at(key).get<std::string>();
}

const json& catalogue() {
  static const json parsed = parseJson(builtinModulesFile(), kOrigin);
  return parsed;
}

ModuleShape build(const std::string& name, const json& entry) {
  const ModuleRecipe recipe = moduleRecipe(name);
  const Servo servo = loadServo(recipe.servo);
  const Board board = loadBoard(recipe.board);
  const ModuleGeometry geometry = deriveModule(servo, board, recipe.horn);
  ModuleShape shape = outerShape(geometry, name);
  if (entry.contains("half_masses_g")) {  // the thesis' simulated module
    const json& masses = entry.at("half_masses_g");
    shape.bodyMass = number(masses, name, "body") / 1000;
    shape.headMass = number(masses, name, "head") / 1000;
    shape.servoTorque = number(entry, name, "servo_torque_nm");
    shape.servoSpeed = number(entry, name, "servo_speed_rad_s");
    if (entry.value("side_connectors_at_face_centre", false)) {
      shape.sideConnectors = true;
      shape.sideConnectorOffset = shape.length / 4;
    }
    return shape;
  }
  // The printed module: the servo and the board sit in the lower part (the body half), the horn's
  // seat in the upper part (the head half).
  const double gramsPerCm3 = kPlaDensity * recipe.infill;
  shape.bodyMass = (recipe.lowerVolumeCm3 * gramsPerCm3 + servo.massGrams + board.massGrams) / 1000;
  shape.headMass = recipe.upperVolumeCm3 * gramsPerCm3 / 1000;
  shape.servoTorque = servo.torqueNm;
  shape.servoSpeed = (std::numbers::pi / 3) / servo.secondsPer60Degrees;
  return shape;
}

}  // namespace

ModuleShape outerShape(const ModuleGeometry& module, const std::string& name) {
  ModuleShape shape;
  shape.name = name;
  shape.width = tenthOfMillimetre(module.side);
  shape.height = tenthOfMillimetre(module.side);
  shape.length = tenthOfMillimetre(module.assembledHeight);
  shape.sideConnectors = module.sideConnectors;
  if (module.sideConnectors)
    shape.sideConnectorOffset = tenthOfMillimetre(module.sideConnectorCentreZ - module.hingeHeight);
  return shape;
}

std::vector<std::string> simulatedModuleNames() {
  std::vector<std::string> names;
  for (const auto& [name, unused] : catalogue().items()) names.push_back(name);
  // The default first, then the printed modules in the file's (alphabetical) order.
  std::erase(names, "thesis");
  names.insert(names.begin(), "thesis");
  return names;
}

ModuleRecipe moduleRecipe(const std::string& name) {
  const json& all = catalogue();
  if (!all.contains(name)) {
    std::string known;
    for (const auto& n : simulatedModuleNames()) known += (known.empty() ? "" : ", ") + n;
    throw Error("unknown module \"" + name + "\" (known: " + known + ")");
  }
  const json& entry = all.at(name);
  ModuleRecipe recipe;
  recipe.name = name;
  recipe.servo = text(entry, name, "servo");
  recipe.board = text(entry, name, "board");
  recipe.horn = text(entry, name, "horn");
  if (entry.contains("printed_volume_cm3")) {
    const json& volumes = entry.at("printed_volume_cm3");
    recipe.lowerVolumeCm3 = number(volumes, name, "lower");
    recipe.upperVolumeCm3 = number(volumes, name, "upper");
    recipe.infill = number(entry, name, "infill");
    if (recipe.infill > 1) throw Error({kOrigin, 0}, "module \"" + name + "\": \"infill\" is a fraction in (0, 1]");
  }
  return recipe;
}

const ModuleShape& simulatedModule(const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, ModuleShape> built;  // never erased: references stay valid
  const std::lock_guard lock(mutex);
  const auto found = built.find(name);
  if (found != built.end()) return found->second;
  moduleRecipe(name);  // throws for an unknown name
  return built.emplace(name, build(name, catalogue().at(name))).first->second;
}

const ModuleShape& defaultModule() {
  static const ModuleShape& thesis = simulatedModule("thesis");
  return thesis;
}

}  // namespace hormodular::cad
