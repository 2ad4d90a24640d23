// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/orientation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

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
  const Orientation shipped[] = {{0, 0, 180}, {0, 90, 0}, {-90, 0, 90},  {90, 0, -90}, {0, 0, 0},
                                 {-90, 0, 0}, {90, 0, 0}, {180, -90, 0}, {180, 0, 0}};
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
  // For every pair of connectors and rotation, a remote module placed by matingRotation has its face
  // against ours, and relativeRotation, given the orientations of the two modules, finds that rotation.
  std::vector<std::pair<Orientation, Rotation>> orientations;  // every orientation in quarter turns
  for (int roll = -90; roll <= 180; roll += 90)
    for (int pitch = -90; pitch <= 180; pitch += 90)
      for (int yaw = -90; yaw <= 180; yaw += 90)
        orientations.push_back({{roll, pitch, yaw}, Orientation{roll, pitch, yaw}.rotation()});
  for (Connector local : kAllConnectors)
    for (Connector remote : kAllConnectors)
      for (int r = 0; r < 4; ++r) {
        const Rotation rel = matingRotation(local, remote, r);
        const Vector3i n = connectorNormal(local);
        EXPECT_EQ(rel * connectorNormal(remote), (Vector3i{-n[0], -n[1], -n[2]}));
        const auto placed =
            std::find_if(orientations.begin(), orientations.end(), [&](const auto& o) { return o.second == rel; });
        ASSERT_NE(placed, orientations.end());
        EXPECT_EQ(relativeRotation(local, Orientation{}, placed->first), r)
            << name(local) << " -> " << name(remote) << " r" << r << ", remote " << placed->first.toString();
      }
}

// docs/spec.md §3.2: the orientation of every module of the thesis' three robots and the mating rotation of
// each of their connections, as the seed's files give them (48 connections, each seen from both
// sides). Typed in from the specification, not read from robots/.
struct SpecConnection {
  int module;
  Connector local;
  int remote;
  int rotation;
};
struct SpecRobot {
  const char* name;
  std::vector<Orientation> orientations;  // by module index
  std::vector<SpecConnection> connections;
};

const SpecRobot kTripod{"MultiDof-7-tripod",
                        {{0, 0, 180}, {0, 90, 0}, {-90, 0, 90}, {90, 0, -90}, {0, 0, 0}, {-90, 0, 0}, {90, 0, 0}},
                        {{0, Connector::Right, 2, 3},
                         {0, Connector::Back, 1, 1},
                         {0, Connector::Left, 3, 1},
                         {1, Connector::Front, 4, 3},
                         {1, Connector::Back, 0, 1},
                         {2, Connector::Front, 5, 3},
                         {2, Connector::Back, 0, 1},
                         {3, Connector::Front, 6, 3},
                         {3, Connector::Back, 0, 1},
                         {4, Connector::Back, 1, 1},
                         {5, Connector::Back, 2, 1},
                         {6, Connector::Back, 3, 1}}};

SpecRobot quad() {
  SpecRobot q = kTripod;
  q.name = "MultiDof-9-quad";
  q.orientations.push_back({180, -90, 0});
  q.orientations.push_back({180, 0, 0});
  q.connections.push_back({0, Connector::Front, 7, 3});
  q.connections.push_back({7, Connector::Front, 8, 3});
  q.connections.push_back({7, Connector::Back, 0, 1});
  q.connections.push_back({8, Connector::Back, 7, 1});
  return q;
}

const SpecRobot kMultiDof11{"MultiDof-11-2",
                            {{0, 0, 180},
                             {0, 90, 0},
                             {-90, 0, 90},
                             {90, 0, -90},
                             {0, 0, 0},
                             {-90, 0, 90},
                             {90, 0, -90},
                             {-90, 0, 0},
                             {90, 0, 0},
                             {-90, 0, 0},
                             {90, 0, 0}},
                            {{0, Connector::Right, 2, 3}, {0, Connector::Back, 1, 1},  {0, Connector::Left, 3, 1},
                             {1, Connector::Front, 4, 3}, {1, Connector::Back, 0, 1},  {2, Connector::Front, 7, 3},
                             {2, Connector::Back, 0, 1},  {3, Connector::Front, 8, 3}, {3, Connector::Back, 0, 1},
                             {4, Connector::Right, 5, 1}, {4, Connector::Back, 1, 1},  {4, Connector::Left, 6, 3},
                             {5, Connector::Front, 9, 3}, {5, Connector::Back, 4, 3},  {6, Connector::Front, 10, 3},
                             {6, Connector::Back, 4, 3},  {7, Connector::Back, 2, 1},  {8, Connector::Back, 3, 1},
                             {9, Connector::Back, 5, 1},  {10, Connector::Back, 6, 1}}};

TEST(Orientation, RelativeRotationOfEveryConnectionOfTheThesisRobots) {
  int checked = 0;
  for (const SpecRobot& robot : {kTripod, quad(), kMultiDof11})
    for (const SpecConnection& c : robot.connections) {
      const Orientation& local = robot.orientations.at(static_cast<size_t>(c.module));
      const Orientation& remote = robot.orientations.at(static_cast<size_t>(c.remote));
      EXPECT_EQ(relativeRotation(c.local, local, remote), c.rotation)
          << robot.name << ": module " << c.module << " " << name(c.local) << " -> module " << c.remote;
      ++checked;
    }
  EXPECT_EQ(checked, 48);
}

}  // namespace
}  // namespace hormodular
