// SPDX-License-Identifier: GPL-3.0-or-later
// Which connectors are bolted together right now: the mutable state of a robot whose parts come
// off and on during a run (scenarios). It starts as the robot description says and changes only by
// detach() and attach(); the description itself never changes.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

// The robot's centre module: the one with the fewest hops to the farthest module (the lowest index
// among equals). The generated kinematic tree is rooted there, and the distance a robot walks is
// the one of the part that keeps it.
int kinematicRoot(const RobotDescription& robot);

class Wiring {
 public:
  explicit Wiring(const RobotDescription& robot);

  int moduleCount() const { return static_cast<int>(connections_.size()); }
  const std::optional<Connection>& at(int module, Connector c) const {
    return connections_.at(static_cast<size_t>(module))[code(c)];
  }
  // The orientation module `module` would read, joints at 0, as bolted now (attach() turns the part).
  const Orientation& orientation(int module) const { return orientations_.at(static_cast<size_t>(module)); }

  // Unbolts module's connector; returns the connection it had. Throws Error when it is free.
  Connection detach(int module, Connector c);
  // Bolts `other`'s connector to `module`'s with the mating rotation seen from `module`; `other`'s
  // part (everything still bolted to it) turns to the orientation the bolt gives. Throws Error when
  // a connector is taken, the modules are already in one part, or the rotation is not 0..3.
  void attach(int module, Connector c, int other, Connector otherConnector, int rotation);

  // Modules reachable from `module` through bolted connectors (itself included), in index order.
  std::vector<int> partOf(int module) const;
  // The part index of every module: parts numbered by their lowest module, in module order.
  std::vector<int> parts() const;

 private:
  std::vector<std::array<std::optional<Connection>, kConnectorCount>> connections_;
  std::vector<Orientation> orientations_;
};

}  // namespace hormodular
