// SPDX-License-Identifier: GPL-3.0-or-later
// Robots made in code rather than read from a file, for tests and benchmarks of scale: snakes and
// random trees of any size, placed without overlapping modules, orientations derived from the
// connections. Deterministic: the same arguments give the same robot on every machine.
#pragma once

#include <cstdint>

#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

// Module i's front bolted to module i+1's back, all hinges parallel (rotation 0): a chain lying
// flat.
RobotPtr makeSnake(int modules);

// A random tree: each new module is bolted with a random connector and rotation to a random free
// connector of a module already placed, skipping spots where it would overlap another module.
RobotPtr makeRandomTree(int modules, std::uint64_t seed);

}  // namespace hormodular
