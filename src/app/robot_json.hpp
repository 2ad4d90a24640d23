// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <nlohmann/json.hpp>

#include "hormodular/gait/module_rule.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular::app {

// What `inspect --json` prints: the name, and per module its index, local ID, orientation, used
// connectors and connections.
nlohmann::json robotJson(const RobotDescription& robot);

// A module's place in the tree as the tree protocol told it (the module rule's inputs; docs/spec.md
// §4.7): `simulate --json` and `discover --json` give it per module as "rule_place".
nlohmann::ordered_json rulePlaceJson(const RulePlace& place);

}  // namespace hormodular::app
