// SPDX-License-Identifier: GPL-3.0-or-later
// Where bolted modules sit relative to each other (joints at 0): the one place for the mating
// geometry, shared by the simulation model and the robot generator.
#pragma once

#include <array>
#include <vector>

#include "hormodular/topology/connector.hpp"
#include "hormodular/topology/module_geometry.hpp"
#include "hormodular/topology/orientation.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

using Vec3 = std::array<double, 3>;

// A module's frame (origin at its hinge) in some other frame.
struct Frame {
  Rotation rotation = Rotation::identity();
  Vec3 position{};

  Vec3 apply(const Vec3& local) const;        // a point given in this frame, in the outer frame
  Frame operator*(const Frame& inner) const;  // `inner` is given in this frame
};

Vec3 rotate(const Rotation& r, const Vec3& v);

// The frame of a module whose `ownConnector` is bolted to `parentConnector` of its parent, with the
// mating rotation seen from the parent, in the parent's frame: the two faces meet centre to centre.
// Both modules are of the kind `module`.
Frame matedFrame(const ModuleShape& module, Connector parentConnector, Connector ownConnector, int rotation);

// How far the boxes of two modules at rest (frames `a` and `b`) overlap, m: along the world axis
// where they overlap least; 0 or less when they are apart or touch. The rotations are quarter
// turns, so both boxes are axis-aligned in the world and these three axes separate any two that
// are apart (the separating axis test of two aligned boxes).
// Every module's frame at rest (joints at 0), breadth-first from module 0, which keeps its place and
// its file orientation: each module placed by mating its connector face with its neighbour's.
std::vector<Frame> restFrames(const RobotDescription& robot, const ModuleShape& module);

double restOverlapDepth(const ModuleShape& module, const Frame& a, const Frame& b);

}  // namespace hormodular
