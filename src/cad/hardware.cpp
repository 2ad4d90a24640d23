// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/cad/hardware.hpp"

#include <cstdint>
#include <nlohmann/json.hpp>

#include "hormodular/error.hpp"
#include "hormodular/files.hpp"
#include "util/json_input.hpp"

namespace hormodular::cad {

const std::map<std::string, std::string>& builtinServoFiles();
const std::map<std::string, std::string>& builtinBoardFiles();

namespace {

using nlohmann::json;

const json& field(const json& object, const std::string& key, const std::string& origin, const std::string& path) {
  if (!object.is_object() || !object.contains(key)) throw Error({origin, 0}, "missing field \"" + path + key + "\"");
  return object.at(key);
}

double positive(const json& object, const std::string& key, const std::string& origin, const std::string& path = "",
                bool allowZero = false) {
  const json& value = field(object, key, origin, path);
  if (!value.is_number()) throw Error({origin, 0}, "field \"" + path + key + "\" is not a number");
  const double number = value.get<double>();
  if (!(number > 0 || (allowZero && number == 0)))
    throw Error({origin, 0}, "field \"" + path + key + "\" must be " + (allowZero ? "zero or more" : "positive"));
  return number;
}

std::string text(const json& object, const std::string& key, const std::string& origin) {
  const json& value = field(object, key, origin, "");
  if (!value.is_string()) throw Error({origin, 0}, "field \"" + key + "\" is not a string");
  return value.get<std::string>();
}

bool looksLikeFile(const std::string& nameOrFile) {
  return nameOrFile.find('/') != std::string::npos || nameOrFile.ends_with(".json");
}

template <class Parse>
auto load(const std::string& nameOrFile, const std::map<std::string, std::string>& builtins, const char* kind,
          Parse parse) {
  if (looksLikeFile(nameOrFile)) return parse(readTextFile(nameOrFile), nameOrFile);
  const auto found = builtins.find(nameOrFile);
  if (found == builtins.end()) {
    std::string known;
    for (const auto& [name, unused] : builtins) known += (known.empty() ? "" : ", ") + name;
    throw Error(std::string("unknown ") + kind + " \"" + nameOrFile + "\" (built in: " + known +
                "; or give a path to a .json file)");
  }
  return parse(found->second, std::string("built-in ") + kind + " " + nameOrFile);
}

std::vector<std::string> names(const std::map<std::string, std::string>& files) {
  std::vector<std::string> result;
  for (const auto& [name, unused] : files) result.push_back(name);
  return result;
}

}  // namespace

Servo parseServo(const std::string& jsonText, const std::string& origin) {
  const json root = parseJson(jsonText, origin);
  Servo servo;
  servo.name = text(root, "name", origin);
  const json& body = field(root, "body", origin, "");
  servo.width = positive(body, "width", origin, "body.");
  servo.length = positive(body, "length", origin, "body.");
  servo.height = positive(body, "height", origin, "body.");
  const json& legs = field(root, "legs", origin, "");
  servo.legHeightFromBottom = positive(legs, "height_from_bottom", origin, "legs.");
  servo.legX = positive(legs, "x", origin, "legs.");
  servo.legY = positive(legs, "y", origin, "legs.");
  servo.legZ = positive(legs, "z", origin, "legs.");
  const json& holes = field(root, "leg_holes", origin, "");
  const json& count = field(holes, "count", origin, "leg_holes.");
  if (!count.is_number_integer() || (count.get<int>() != 2 && count.get<int>() != 4))
    throw Error({origin, 0}, "field \"leg_holes.count\" must be 2 (one per leg) or 4 (two per leg)");
  servo.legHoleCount = count.get<int>();
  servo.legHoleRadius = positive(holes, "radius", origin, "leg_holes.");
  servo.legHoleX = positive(holes, "x", origin, "leg_holes.", true);
  servo.legHoleY = positive(holes, "y", origin, "leg_holes.");
  const json& axis = field(root, "output_axis", origin, "");
  servo.axisHeightAboveBody = positive(axis, "height_above_body", origin, "output_axis.");
  servo.axisRadius = positive(axis, "radius", origin, "output_axis.");
  servo.axisPositionAlongLength = positive(axis, "position_along_length", origin, "output_axis.");
  servo.hornSeatDistance = positive(root, "horn_seat_distance", origin);
  servo.massGrams = positive(root, "mass_g", origin);
  servo.torqueNm = positive(root, "torque_nm", origin);
  servo.secondsPer60Degrees = positive(root, "speed_s_per_60deg", origin);
  if (servo.legHeightFromBottom + servo.legZ > servo.height)
    throw Error({origin, 0}, "the legs (legs.height_from_bottom + legs.z) stand above the body's top");
  if (servo.axisPositionAlongLength >= servo.length)
    throw Error({origin, 0}, "output_axis.position_along_length is beyond the body's length");
  const json& horns = field(root, "horns", origin, "");
  if (!horns.is_object() || horns.empty()) throw Error({origin, 0}, "field \"horns\" must list at least one horn");
  for (const auto& [name, spec] : horns.items()) {
    const std::string path = "horns." + name + ".";
    Horn horn;
    horn.topHeight = positive(spec, "top_h", origin, path);
    horn.topRadius = positive(spec, "top_r", origin, path);
    horn.hubHeight = positive(spec, "hub_h", origin, path);
    horn.hubRadius = positive(spec, "hub_r", origin, path);
    if (spec.contains("arms")) {
      const json& arms = spec.at("arms");
      if (!arms.is_number_integer() || arms.get<std::int64_t>() < 1 || arms.get<std::int64_t>() > kMaxHornArms)
        throw Error({origin, 0},
                    "field \"" + path + "arms\" must be a whole number in [1, " + std::to_string(kMaxHornArms) + "]");
      horn.arms = static_cast<int>(arms.get<std::int64_t>());
      horn.armRadius = positive(spec, "arm_r", origin, path);
      horn.armDistance = positive(spec, "arm_distance", origin, path);
      if (spec.contains("arm_shift")) horn.armShift = positive(spec, "arm_shift", origin, path, true);
      if (horn.armShift >= horn.armDistance)
        throw Error({origin, 0}, "field \"" + path + "arm_shift\" must be shorter than arm_distance");
    }
    servo.horns[name] = horn;
  }
  return servo;
}

Board parseBoard(const std::string& jsonText, const std::string& origin) {
  const json root = parseJson(jsonText, origin);
  Board board;
  board.name = text(root, "name", origin);
  board.thickness = positive(root, "thickness", origin);
  board.side = positive(root, "side", origin);
  board.drillDiameter = positive(root, "drill_diameter", origin);
  const json& spacing = field(root, "drill_spacing", origin, "");
  if (!spacing.is_array() || spacing.size() != 2 || !spacing[0].is_number() || !spacing[1].is_number() ||
      spacing[0].get<double>() <= 0 || spacing[1].get<double>() <= 0)
    throw Error({origin, 0}, "field \"drill_spacing\" must be [x, y], two positive numbers");
  board.drillSpacingX = spacing[0].get<double>();
  board.drillSpacingY = spacing[1].get<double>();
  board.massGrams = positive(root, "mass_g", origin);
  if (board.drillSpacingX + board.drillDiameter >= board.side ||
      board.drillSpacingY + board.drillDiameter >= board.side)
    throw Error({origin, 0}, "the drills (drill_spacing + drill_diameter) do not fit on the board's side");
  return board;
}

Servo loadServo(const std::string& nameOrFile) {
  return load(nameOrFile, builtinServoFiles(), "servo", parseServo);
}
Board loadBoard(const std::string& nameOrFile) {
  return load(nameOrFile, builtinBoardFiles(), "board", parseBoard);
}
std::vector<std::string> builtinServoNames() {
  return names(builtinServoFiles());
}
std::vector<std::string> builtinBoardNames() {
  return names(builtinBoardFiles());
}

}  // namespace hormodular::cad
