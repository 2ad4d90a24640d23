// SPDX-License-Identifier: GPL-3.0-or-later
// The parts a module is built around: a hobby servo (with its horns) and a square control board.
// They are data (hardware/servos/*.json, hardware/boards/*.json), compiled in as defaults.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace hormodular::cad {

// A horn has 1..kMaxHornArms arms (servo horns come with 1, 2, 4, 6 or 8); each is a hull in the
// OpenSCAD source, so the count bounds the work.
inline constexpr int kMaxHornArms = 12;

struct Horn {
  double topHeight = 0, topRadius = 0;  // the flat disk seated in the upper part
  double hubHeight = 0, hubRadius = 0;  // the hub on the servo's output axis
  int arms = 0;                         // 0: a rounded (disk) horn
  double armRadius = 0, armDistance = 0;
  double armShift = 0;  // 4-arm horns: the arms across the first pair are this much shorter
};

struct Servo {
  std::string name;
  double width = 0, length = 0, height = 0;  // body
  double legHeightFromBottom = 0, legX = 0, legY = 0, legZ = 0;
  int legHoleCount = 0;
  double legHoleRadius = 0, legHoleX = 0, legHoleY = 0;  // y: from the leg's outer end
  double axisHeightAboveBody = 0, axisRadius = 0, axisPositionAlongLength = 0;
  double hornSeatDistance = 0;  // from the body's top to the horn's outer face
  double massGrams = 0;
  double torqueNm = 0, secondsPer60Degrees = 0;
  std::map<std::string, Horn> horns;
};

struct Board {
  std::string name;
  double thickness = 0, side = 0, drillDiameter = 0, drillSpacingX = 0, drillSpacingY = 0;
  double massGrams = 0;
};

// JSON text -> part; errors name `origin` and the missing or bad field.
Servo parseServo(const std::string& json, const std::string& origin);
Board parseBoard(const std::string& json, const std::string& origin);

// A built-in name (futaba-s3003, towerpro-sg90 / skymega, small) or a path to a .json file.
Servo loadServo(const std::string& nameOrFile);
Board loadBoard(const std::string& nameOrFile);
std::vector<std::string> builtinServoNames();
std::vector<std::string> builtinBoardNames();

}  // namespace hormodular::cad
