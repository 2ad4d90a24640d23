// SPDX-License-Identifier: GPL-3.0-or-later
// The one place for the REPY-2.1 module's dimensions and masses (SPEC §2).
#pragma once

#include <array>

#include "hormodular/topology/connector.hpp"

namespace hormodular::module_geometry {

inline constexpr double kLength = 0.0826;  // m, along Y (front is +Y); also the front-to-back pitch
inline constexpr double kWidth = 0.055;    // m, along X (the hinge axis)
inline constexpr double kHeight = 0.055;   // m, along Z
inline constexpr double kHalfMass = 0.025;  // kg, each of the two halves
inline constexpr double kJointRangeDeg = 90.0;

// The body half spans y in [-kLength/2, 0] and holds the back connector; the head half spans
// y in [0, kLength/2] and holds the front, right and left connectors. The hinge is at the origin.
enum class Half { Body, Head };

constexpr Half halfOf(Connector c) { return c == Connector::Back ? Half::Body : Half::Head; }

// Centre of a connector's face in the module frame (joint at 0).
constexpr std::array<double, 3> connectorFaceCentre(Connector c) {
  switch (c) {
    case Connector::Front: return {0, kLength / 2, 0};
    case Connector::Back: return {0, -kLength / 2, 0};
    case Connector::Right: return {kWidth / 2, kLength / 4, 0};
    case Connector::Left: return {-kWidth / 2, kLength / 4, 0};
  }
  return {0, 0, 0};
}

}  // namespace hormodular::module_geometry
