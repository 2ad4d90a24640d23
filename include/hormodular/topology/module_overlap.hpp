// SPDX-License-Identifier: GPL-3.0-or-later
// Whether a robot can be bolted together: no two modules' boxes overlap at rest (joints at 0), as
// the placement (src/topology/placement.cpp) puts them. The one check the robot file readers,
// `inspect`, the Python RobotBuilder, the random-tree generator and the MuJoCo model share. The
// boxes depend on the module the robot is built of (the cad package's catalogue), so the caller
// gives it.
#pragma once

#include <optional>

#include "hormodular/topology/module_geometry.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

// Boxes closer than this are touching, not overlapping: two modules bolted face to face share a face.
inline constexpr double kModuleTouchingTolerance = 1e-6;  // m

// Two modules whose boxes overlap at rest; module < other. depth: how far they overlap along the
// axis where they overlap least (m).
struct ModuleOverlap {
  int module = 0;
  int other = 0;
  double depth = 0;
};

// The first overlapping pair (by the lower index, then the higher) of a robot built of `module`.
std::optional<ModuleOverlap> findModuleOverlap(const RobotDescription& robot, const ModuleShape& module);

// Throws Error (the robot's file, at the later module's line) naming both modules when two overlap.
void requireModulesApart(const RobotDescription& robot, const ModuleShape& module);

}  // namespace hormodular
