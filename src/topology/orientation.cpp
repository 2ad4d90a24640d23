// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/orientation.hpp"

#include <cstdlib>
#include <stdexcept>

namespace hormodular {

namespace {
int quarterCos(int quarterTurns) {
  constexpr int kCos[4] = {1, 0, -1, 0};
  return kCos[((quarterTurns % 4) + 4) % 4];
}
int quarterSin(int quarterTurns) {
  constexpr int kSin[4] = {0, 1, 0, -1};
  return kSin[((quarterTurns % 4) + 4) % 4];
}
int quarterTurnsOf(int degrees) {
  return degrees / 90;
}
}  // namespace

Rotation Rotation::identity() {
  return Rotation{{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}};
}

Rotation Rotation::aboutX(int q) {
  const int c = quarterCos(q), s = quarterSin(q);
  return Rotation{{{{1, 0, 0}, {0, c, -s}, {0, s, c}}}};
}

Rotation Rotation::aboutY(int q) {
  const int c = quarterCos(q), s = quarterSin(q);
  return Rotation{{{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}}};
}

Rotation Rotation::aboutZ(int q) {
  const int c = quarterCos(q), s = quarterSin(q);
  return Rotation{{{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}}};
}

Rotation Rotation::operator*(const Rotation& o) const {
  Rotation r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r.m[i][j] += m[i][k] * o.m[k][j];
  return r;
}

Vector3i Rotation::operator*(const Vector3i& v) const {
  Vector3i r{};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) r[i] += m[i][k] * v[k];
  return r;
}

Rotation Rotation::transposed() const {
  Rotation r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = m[j][i];
  return r;
}

Orientation orientationOf(const Rotation& rotation) {
  constexpr int kAngles[] = {0, 90, -90, 180};  // the order breaks ties between equal sums
  std::optional<Orientation> best;
  for (int yaw : kAngles)
    for (int pitch : kAngles)
      for (int roll : kAngles) {
        const Orientation candidate{roll, pitch, yaw};
        if (candidate.rotation() != rotation) continue;
        const auto size = [](const Orientation& o) { return std::abs(o.roll) + std::abs(o.pitch) + std::abs(o.yaw); };
        if (!best || size(candidate) < size(*best)) best = candidate;
      }
  if (!best) throw std::invalid_argument("orientationOf: not a rotation by quarter turns");
  return *best;
}

Rotation Orientation::rotation() const {
  return Rotation::aboutX(quarterTurnsOf(yaw)) * Rotation::aboutY(quarterTurnsOf(pitch)) *
         Rotation::aboutZ(quarterTurnsOf(roll));
}

std::string Orientation::toString() const {
  return std::to_string(roll) + " " + std::to_string(pitch) + " " + std::to_string(yaw);
}

Vector3i connectorNormal(Connector c) {
  switch (c) {
    case Connector::Front:
      return {0, 1, 0};
    case Connector::Right:
      return {1, 0, 0};
    case Connector::Back:
      return {0, -1, 0};
    case Connector::Left:
      return {-1, 0, 0};
  }
  return {0, 0, 0};
}

Vector3i rotationAxis(Connector c) {
  return (c == Connector::Front || c == Connector::Back) ? Vector3i{0, 1, 0} : Vector3i{1, 0, 0};
}

Rotation quarterTurnsAbout(Connector local, int quarterTurns) {
  return (local == Connector::Front || local == Connector::Back) ? Rotation::aboutY(quarterTurns)
                                                                 : Rotation::aboutX(quarterTurns);
}

Rotation matingRotation(Connector local, Connector remote, int rotation) {
  // Turn about Z until the remote face normal points against the local one, then apply the mating
  // rotation about the local connector axis (which keeps the faces opposite).
  const Vector3i target = connectorNormal(local);
  const Vector3i wanted{-target[0], -target[1], -target[2]};
  for (int q = 0; q < 4; ++q) {
    const Rotation alignFaces = Rotation::aboutZ(q);
    if (alignFaces * connectorNormal(remote) == wanted) return quarterTurnsAbout(local, rotation) * alignFaces;
  }
  return Rotation::identity();  // unreachable: all normals lie in the XY plane
}

std::optional<int> relativeRotation(Connector local, const Orientation& localOrientation,
                                    const Orientation& remoteOrientation) {
  const Rotation relative = localOrientation.rotation().transposed() * remoteOrientation.rotation();
  const Vector3i z{0, 0, 1};
  const Vector3i remoteZ = relative * z;
  for (int q = 0; q < kRotationCount; ++q)
    if (quarterTurnsAbout(local, q) * z == remoteZ) return q;
  return std::nullopt;
}

}  // namespace hormodular
