// SPDX-License-Identifier: GPL-3.0-or-later
// The places the tree protocol gives the modules (RulePlace, the module rule's inputs), worked out
// from the robot description alone: what every module should find out from its hormones. The
// modules never see this (they know only their ports); tests, benchmarks and reports do.
#pragma once

#include <vector>

#include "hormodular/gait/module_rule.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

// The tree's centre, or its two centres (adjacent, in increasing index): the modules whose farthest
// module is nearest. The tree protocol roots the tree at its centre; of two, at the one its
// hormones pick (the physical robot breaks the tie: ProtocolOutcome::headModule says which).
std::vector<int> treeCentres(const RobotDescription& robot);

// Every module's place, by module index, in the tree rooted at module `root`: the root's children,
// the height of each module's subtree and of the rest of the tree through its parent, the
// connectors and mating rotation it hangs by, and its orientation as the robot file gives it.
// Throws Error when `root` is not a module of the robot.
std::vector<RulePlace> rulePlacesOf(const RobotDescription& robot, int root);

}  // namespace hormodular
