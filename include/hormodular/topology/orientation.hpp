// SPDX-License-Identifier: GPL-3.0-or-later
// Module orientations (Tait-Bryan roll/pitch/yaw in multiples of 90°) and the exact rotation algebra
// used to relate two bolted modules (docs/spec.md §3.3, thesis §3.3.12).
#pragma once

#include <array>
#include <optional>
#include <string>

#include "hormodular/topology/connector.hpp"

namespace hormodular {

// Exact integer rotation matrix (entries in {-1, 0, 1}): orientations are multiples of 90°.
struct Rotation {
  std::array<std::array<int, 3>, 3> m{};

  static Rotation identity();
  static Rotation aboutX(int quarterTurns);
  static Rotation aboutY(int quarterTurns);
  static Rotation aboutZ(int quarterTurns);

  Rotation operator*(const Rotation& other) const;
  std::array<int, 3> operator*(const std::array<int, 3>& v) const;
  Rotation transposed() const;
  bool operator==(const Rotation&) const = default;
};

using Vector3i = std::array<int, 3>;

// What an IMU would report, in degrees. Roll is about Z, pitch about Y, yaw about X (thesis §3.3.12).
struct Orientation {
  int roll = 0;
  int pitch = 0;
  int yaw = 0;

  // Rx(yaw) · Ry(pitch) · Rz(roll): the module's frame expressed in the world frame.
  Rotation rotation() const;
  std::string toString() const;  // "roll pitch yaw"
  bool operator==(const Orientation&) const = default;
};

// The Tait-Bryan angles of a quarter-turn rotation: the smallest |roll| + |pitch| + |yaw| that gives
// it, ties broken in a fixed order (so the same rotation always reads the same).
Orientation orientationOf(const Rotation& rotation);

// Outward normal of a connector face in the module frame (front +Y, right +X, back -Y, left -X).
Vector3i connectorNormal(Connector c);
// The axis the mating rotation is counted about: Y for front/back, X for right/left.
Vector3i rotationAxis(Connector c);
Rotation quarterTurnsAbout(Connector local, int quarterTurns);

// The rotation of a remote module relative to the local one when the local connector is bolted to
// the remote connector with the given mating rotation: the faces are opposite and the remote Z axis
// is the local Z turned `rotation` quarter turns about rotationAxis(local).
Rotation matingRotation(Connector local, Connector remote, int rotation);

// The mating rotation (0..3) seen from `local`, from the two orientations, as docs/spec.md §3.3 computes it:
// map Z through R_local⁻¹·R_remote and count the quarter turns about the connector axis that bring
// Z onto it. nullopt when no count does (the orientations cannot belong to bolted modules).
std::optional<int> relativeRotation(Connector local, const Orientation& localOrientation,
                                    const Orientation& remoteOrientation);

}  // namespace hormodular
