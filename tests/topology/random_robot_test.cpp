// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/random_robot.hpp"

#include <gtest/gtest.h>

#include <set>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/topology/robot_writer.hpp"

namespace hormodular {
namespace {

const char* const kPinnedShape = "0R>1B1 0B>4B2 1F>2R1 1R>5L3 2L>3F3 ";

TEST(PortableRandom, IsSplitMix64) {
  // Reference values of splitmix64 seeded with 0 (Vigna's splitmix64.c).
  PortableRandom random(0);
  EXPECT_EQ(random.next(), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(random.next(), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(random.next(), 0x06c45d188009454fULL);
}

TEST(PortableRandom, BoundedDrawsCoverTheRangeAndStayInIt) {
  PortableRandom random(42);
  std::vector<int> counts(6, 0);
  for (int k = 0; k < 6000; ++k) {
    const int r = random.below(6);
    ASSERT_GE(r, 0);
    ASSERT_LT(r, 6);
    ++counts[static_cast<size_t>(r)];
  }
  for (int c : counts) EXPECT_GT(c, 800);  // 1000 expected each; 800 is > 6 standard deviations off
  EXPECT_EQ(PortableRandom(7).below(1), 0);
  EXPECT_THROW(random.below(std::uint64_t{0}), std::invalid_argument);
  EXPECT_THROW(random.below(-3), std::invalid_argument);
}

int edges(const RobotDescription& robot) {
  int used = 0;
  for (const auto& m : robot.modules()) used += m.usedConnectors();
  return used / 2;
}

TEST(RandomTree, IsAValidTreeBuiltWithoutOrientations) {
  for (int n : {1, 2, 5, 17, 100, 1000}) {
    const RobotDraft draft = randomTreeDraft(n, 1234, cad::defaultModule());
    ASSERT_EQ(static_cast<int>(draft.modules.size()), n);
    for (const auto& m : draft.modules) EXPECT_FALSE(m.orientation.has_value());
    const RobotPtr robot = RobotDescription::validate(draft);
    EXPECT_EQ(robot->moduleCount(), n);
    EXPECT_EQ(edges(*robot), n - 1);
    EXPECT_EQ(robot->module(0).orientation, (Orientation{0, 0, 0}));
  }
}

TEST(RandomTree, IsTheSameForASeedAndDiffersBetweenSeeds) {
  EXPECT_EQ(robotXml(*randomTree(40, 9, cad::defaultModule())), robotXml(*randomTree(40, 9, cad::defaultModule())));
  std::set<std::string> robots;
  for (std::uint64_t seed = 0; seed < 20; ++seed) robots.insert(robotXml(*randomTree(12, seed, cad::defaultModule())));
  EXPECT_EQ(robots.size(), 20u);
}

TEST(RandomTree, UsesEveryConnectorRotationAndBranchingAcrossSeeds) {
  std::set<std::pair<int, int>> faces;  // (local connector, remote connector)
  std::set<int> rotations;
  int branching = 0;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const RobotPtr robot = randomTree(30, seed, cad::defaultModule());
    for (const auto& m : robot->modules()) {
      if (m.usedConnectors() >= 3) ++branching;
      for (const auto& c : m.connections)
        if (c) {
          faces.insert({code(c->local), code(c->remote)});
          rotations.insert(c->rotation);
        }
    }
  }
  EXPECT_EQ(faces.size(), 16u);
  EXPECT_EQ(rotations.size(), 4u);
  EXPECT_GT(branching, 30);
}

TEST(RandomTree, IsPinnedForASeed) {
  // Pins the generator's draw order: tests and benchmarks of other packages name robots by seed.
  const auto robot = randomTree(6, 2026, cad::defaultModule());
  std::string shape;
  for (const auto& m : robot->modules())
    for (const auto& c : m.connections)
      if (c && m.index < c->module)
        shape += std::to_string(m.index) + letter(c->local) + ">" + std::to_string(c->module) + letter(c->remote) +
                 std::to_string(c->rotation) + " ";
  EXPECT_EQ(shape, kPinnedShape);
}

TEST(Snake, IsAStraightChainOfFrontToBackConnections) {
  const auto robot = snake(5);
  ASSERT_EQ(robot->moduleCount(), 5);
  for (const auto& m : robot->modules()) {
    EXPECT_EQ(m.orientation, (Orientation{0, 0, 0}));
    if (m.index + 1 < 5) {
      EXPECT_EQ(m.at(Connector::Front)->module, m.index + 1);
      EXPECT_EQ(m.at(Connector::Front)->remote, Connector::Back);
      EXPECT_EQ(m.at(Connector::Front)->rotation, 0);
    }
  }
  EXPECT_EQ(robot->module(0).localId.value(), 83506u);
  EXPECT_EQ(robot->module(4).localId.value(), 78896u);
  EXPECT_THROW(snake(0), std::invalid_argument);
}

TEST(Renumbered, KeepsThePhysicalRobot) {
  const auto robot = randomTree(25, 5, cad::defaultModule());
  const auto permutation = randomPermutation(25, 77);
  EXPECT_NE(permutation, randomPermutation(25, 78));
  const auto shuffled = renumbered(*robot, permutation);
  for (const auto& m : robot->modules()) {
    const auto& moved = shuffled->module(permutation[static_cast<size_t>(m.index)]);
    EXPECT_EQ(moved.localId, m.localId);
    EXPECT_EQ(moved.orientation, m.orientation);
    for (Connector c : kAllConnectors) {
      ASSERT_EQ(moved.at(c).has_value(), m.at(c).has_value());
      if (m.at(c)) {
        EXPECT_EQ(moved.at(c)->module, permutation[static_cast<size_t>(m.at(c)->module)]);
      }
    }
  }
  EXPECT_THROW(renumbered(*robot, std::vector<int>(25, 0)), std::invalid_argument);
}

}  // namespace
}  // namespace hormodular
