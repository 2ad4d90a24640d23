// SPDX-License-Identifier: GPL-3.0-or-later
// The module as the placement and the simulation see it: two boxes on one hinge (docs/spec.md §2). The
// values are never typed here: they come from the printable module's description
// (hormodular/cad/module_catalogue.hpp), so the printed and the simulated module are one.
#pragma once

#include <array>
#include <string>

#include "hormodular/topology/connector.hpp"

namespace hormodular {

// Immutable description of one kind of module. Module frame: hinge at the origin, long axis +Y
// (front), hinge axis X, Z up when the module lies flat. The body half spans y in [-length/2, 0]
// and holds the back connector; the head half spans y in [0, length/2] and holds the front, right
// and left connectors.
struct ModuleShape {
  std::string name;
  double width = 0;                   // m, along X (the hinge axis)
  double length = 0;                  // m, along Y; also the front-to-back pitch of two bolted modules
  double height = 0;                  // m, along Z
  bool sideConnectors = false;        // whether the head half has right and left connectors
  double sideConnectorOffset = 0;     // m, along +Y from the hinge: centre of their drill pattern
  double bodyMass = 0, headMass = 0;  // kg
  double jointRangeDeg = 90;
  double servoTorque = 0;  // N·m, the servo's stall torque (the settings' torque limit starts here)
  double servoSpeed = 0;   // rad/s, its top speed (the settings' speed limit starts here)

  // Centre of a connector's face in the module frame (joint at 0).
  std::array<double, 3> connectorFaceCentre(Connector c) const {
    switch (c) {
      case Connector::Front:
        return {0, length / 2, 0};
      case Connector::Back:
        return {0, -length / 2, 0};
      case Connector::Right:
        return {width / 2, sideConnectorOffset, 0};
      case Connector::Left:
        return {-width / 2, sideConnectorOffset, 0};
    }
    return {0, 0, 0};
  }
  bool operator==(const ModuleShape&) const = default;
};

namespace module_geometry {

enum class Half { Body, Head };

constexpr Half halfOf(Connector c) {
  return c == Connector::Back ? Half::Body : Half::Head;
}

}  // namespace module_geometry

}  // namespace hormodular
