// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <string>

#include "hormodular/sim/settings.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

// The MuJoCo model (MJCF text) of the whole robot, generated from its description: two boxes per
// module on a ±90° hinge about X, modules placed by mating connector faces, resting on a floor.
// Throws Error when the placed modules' orientations disagree with the robot file.
std::string generateMjcf(const RobotDescription& robot, const SimulationSettings& settings);

// MJCF names, shared by the generator and the backend.
std::string moduleBodyName(int module);   // the body half
std::string moduleHeadName(int module);   // the head half
std::string jointName(int module);

}  // namespace hormodular
