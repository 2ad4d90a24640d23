// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <nlohmann/json.hpp>

#include "hormodular/topology/robot_description.hpp"

namespace hormodular::app {

// What `inspect --json` prints: the name, and per module its index, local ID, orientation, used
// connectors and connections.
nlohmann::json robotJson(const RobotDescription& robot);

}  // namespace hormodular::app
