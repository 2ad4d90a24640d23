// SPDX-License-Identifier: GPL-3.0-or-later
// Robots made in code, for tests and benchmarks. They are built as a user writes a robot file:
// connections with the mating rotation on one side, no orientations (module 0 is 0 0 0), then
// validated. The same arguments give the same robot on every platform and standard library.
#pragma once

#include <cstdint>
#include <vector>

#include "hormodular/portable_random.hpp"
#include "hormodular/topology/module_geometry.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

// A random tree of `modules` modules that could be bolted together: each new module is bolted by a
// random one of its connectors to a random free connector of a random module already placed, with a
// random mating rotation, and no two modules overlap at rest (joints at 0; an attachment that would
// overlap is drawn again: `module` gives the boxes, e.g. cad::defaultModule()). The rotation is
// written on the older module's side only.
RobotDraft randomTreeDraft(int modules, std::uint64_t seed, const ModuleShape& module);
RobotPtr randomTree(int modules, std::uint64_t seed, const ModuleShape& module);

// A straight chain: the front of module i bolted to the back of module i+1 with rotation 0.
RobotDraft snakeDraft(int modules);
RobotPtr snake(int modules);

// The tree's radius: the fewest connections from any one module to the one farthest from it (the
// tree protocol's discovery bound is 2 · radius + 1).
int treeRadius(const RobotDescription& robot);

// The same physical robot with module i renumbered newIndexOf[i] (a permutation of 0..n-1).
RobotPtr renumbered(const RobotDescription& robot, const std::vector<int>& newIndexOf);
// A permutation of 0..n-1 drawn from the seed (Fisher–Yates with PortableRandom).
std::vector<int> randomPermutation(int n, std::uint64_t seed);

}  // namespace hormodular
