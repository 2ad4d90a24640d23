// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "hormodular/topology/orientation.hpp"

namespace hormodular {
namespace {

TEST(Orientation, RotationIsYawPitchRollAboutXYZ) {
  // Yaw 90 turns Y onto Z (rotation about X).
  EXPECT_EQ((Orientation{0, 0, 90}.rotation() * Vector3i{0, 1, 0}), (Vector3i{0, 0, 1}));
  // Pitch 90 turns Z onto X (rotation about Y).
  EXPECT_EQ((Orientation{0, 90, 0}.rotation() * Vector3i{0, 0, 1}), (Vector3i{1, 0, 0}));
  // Roll 90 turns X onto Y (rotation about Z).
  EXPECT_EQ((Orientation{90, 0, 0}.rotation() * Vector3i{1, 0, 0}), (Vector3i{0, 1, 0}));
}

TEST(Orientation, RelativeRotationOfTheTripodCentre) {
  const Orientation centre{0, 0, 180};
  EXPECT_EQ(relativeRotation(Connector::Right, centre, Orientation{-90, 0, 90}), 3);
  EXPECT_EQ(relativeRotation(Connector::Back, centre, Orientation{0, 90, 0}), 1);
  EXPECT_EQ(relativeRotation(Connector::Left, centre, Orientation{90, 0, -90}), 1);
}

TEST(Orientation, AnglesOfARotationReadAsTheShippedRobotsWriteThem) {
  const Orientation shipped[] = {{0, 0, 180}, {0, 90, 0}, {-90, 0, 90}, {90, 0, -90}, {0, 0, 0},
                                 {-90, 0, 0}, {90, 0, 0},  {180, -90, 0}, {180, 0, 0}};
  for (const auto& o : shipped) EXPECT_EQ(orientationOf(o.rotation()), o) << o.toString();
  int distinct = 0;
  std::vector<Rotation> seen;
  for (int r = 0; r < 4; ++r)
    for (int p = 0; p < 4; ++p)
      for (int y = 0; y < 4; ++y) {
        const Rotation rot = Orientation{90 * r, 90 * p, 90 * y}.rotation();
        EXPECT_EQ(orientationOf(rot).rotation(), rot);
        if (std::find(seen.begin(), seen.end(), rot) == seen.end()) {
          seen.push_back(rot);
          ++distinct;
        }
      }
  EXPECT_EQ(distinct, 24);  // every rotation of the cube
}

TEST(Orientation, SameOrientationIsRotationZero) {
  for (Connector c : kAllConnectors) EXPECT_EQ(relativeRotation(c, {}, {}), 0);
}

TEST(Orientation, ImpossibleRelativeOrientationHasNoRotation) {
  // The remote Z axis lies along the front connector's axis: no quarter turn about Y gives it.
  EXPECT_EQ(relativeRotation(Connector::Front, {}, Orientation{0, 0, 90}), std::nullopt);
}

TEST(Orientation, MatingRotationAgreesWithRelativeRotation) {
  // For every pair of connectors and rotation, a remote module placed by matingRotation is seen
  // by relativeRotation with that same rotation, and its face points against ours.
  for (Connector local : kAllConnectors)
    for (Connector remote : kAllConnectors)
      for (int r = 0; r < 4; ++r) {
        const Rotation rel = matingRotation(local, remote, r);
        const Vector3i n = connectorNormal(local);
        EXPECT_EQ(rel * connectorNormal(remote), (Vector3i{-n[0], -n[1], -n[2]}));
        const Vector3i z{0, 0, 1};
        EXPECT_EQ(rel * z, quarterTurnsAbout(local, r) * z);
      }
}

}  // namespace
}  // namespace hormodular
