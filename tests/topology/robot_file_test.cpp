// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <filesystem>

#include "hormodular/topology/robot_description.hpp"
#include "test_names.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

std::vector<std::uint32_t> localIds(const std::string& robotFile) {
  const auto loaded = loadRobotFile(kSource / "robots" / robotFile);
  std::vector<std::uint32_t> ids;
  for (const auto& m : loaded.robot->modules()) ids.push_back(m.localId.value());
  return ids;
}

// Expected IDs derived by hand from docs/spec.md §3.2 and the formula of §3.3:
// c = remote connector + 4 * rotation (16 when free), ID = c_front + 17 c_right + 289 c_back + 4913 c_left.
constexpr std::uint32_t kLeg = 16 + 16 * 17 + (0 + 4 * 1) * 289 + 16 * 4913;  // back -> front r1
constexpr std::uint32_t kCentre = 16 + (2 + 4 * 3) * 17 + (2 + 4 * 1) * 289 + (2 + 4 * 1) * 4913;
constexpr std::uint32_t kTail = (2 + 4 * 3) + 16 * 17 + (2 + 4 * 1) * 289 + 16 * 4913;  // front->back r3, back->back r1
constexpr std::uint32_t kRightShoulder = (2 + 4 * 3) + 16 * 17 + (1 + 4 * 1) * 289 + 16 * 4913;
constexpr std::uint32_t kLeftShoulder = (2 + 4 * 3) + 16 * 17 + (3 + 4 * 1) * 289 + 16 * 4913;

TEST(ShippedRobots, TripodIds) {
  static_assert(kCentre == 31466);
  EXPECT_EQ(localIds("multidof-7-tripod.xml"),
            (std::vector<std::uint32_t>{kCentre, kTail, kRightShoulder, kLeftShoulder, kLeg, kLeg, kLeg}));
}

TEST(ShippedRobots, QuadIds) {
  constexpr std::uint32_t quadCentre = (2 + 4 * 3) + (2 + 4 * 3) * 17 + (2 + 4 * 1) * 289 + (2 + 4 * 1) * 4913;
  constexpr std::uint32_t frontShoulder = (2 + 4 * 3) + 16 * 17 + (0 + 4 * 1) * 289 + 16 * 4913;
  EXPECT_EQ(localIds("multidof-9-quad.xml"),
            (std::vector<std::uint32_t>{quadCentre, kTail, kRightShoulder, kLeftShoulder, kLeg, kLeg, kLeg,
                                        frontShoulder, kLeg}));
}

TEST(ShippedRobots, MultiDof11Ids) {
  constexpr std::uint32_t rearShoulder = 16 + (2 + 4 * 1) * 17 + (0 + 4 * 1) * 289 + (2 + 4 * 3) * 4913;
  static_assert(rearShoulder == 70056);
  constexpr std::uint32_t limb5 = (2 + 4 * 3) + 16 * 17 + (1 + 4 * 3) * 289 + 16 * 4913;
  constexpr std::uint32_t limb6 = (2 + 4 * 3) + 16 * 17 + (3 + 4 * 3) * 289 + 16 * 4913;
  EXPECT_EQ(localIds("multidof-11-2.xml"),
            (std::vector<std::uint32_t>{kCentre, kTail, kRightShoulder, kLeftShoulder, rearShoulder, limb5, limb6, kLeg,
                                        kLeg, kLeg, kLeg}));
}

TEST(ShippedRobots, KusanagiIds) {
  EXPECT_EQ(localIds("kusanagi-2.xml"), (std::vector<std::uint32_t>{83506, 78896}));
}

TEST(ShippedRobots, RotationsAreTheDeclaredOnes) {
  const auto loaded = loadRobotFile(kSource / "robots/multidof-11-2.xml");
  const auto& m4 = loaded.robot->module(4);
  EXPECT_EQ(m4.at(Connector::Right)->rotation, 1);
  EXPECT_EQ(m4.at(Connector::Left)->rotation, 3);
  EXPECT_EQ(loaded.robot->module(5).at(Connector::Back)->rotation, 3);
  EXPECT_EQ(loaded.robot->name(), "MultiDof-11-2");
  EXPECT_TRUE(loaded.notes.empty());
}

TEST(RobotFile, SeedFileLoadsWithNotes) {
  const auto loaded = loadRobotFile(kSource / "tests/data/seed-kusanagi-2.xml");
  EXPECT_EQ(loaded.robot->moduleCount(), 2);
  EXPECT_EQ(loaded.robot->module(0).localId.value(), 83506u);
  EXPECT_EQ(loaded.robot->serialPort(), "/dev/ttyUSB0");
  ASSERT_EQ(loaded.notes.size(), 2u);
  EXPECT_EQ(loaded.notes[0].where.line, 2);
  EXPECT_NE(loaded.notes[0].message.find("simulationFile"), std::string::npos);
  EXPECT_EQ(loaded.notes[1].where.line, 6);
  // Relative paths resolve against the robot file's folder.
  EXPECT_EQ(loaded.robot->frequencyTable()->filename(), "frequencies.txt");
  EXPECT_TRUE(loaded.robot->frequencyTable()->is_absolute());
}

struct BadFile {
  const char* name;
  int line;
  const char* problem;
};

class BadRobotFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadRobotFile, IsRejectedWithLineAndProblem) {
  const BadFile& bad = GetParam();
  const auto file = kSource / "tests/data" / (std::string("bad-") + bad.name + ".xml");
  ASSERT_TRUE(std::filesystem::exists(file)) << file;
  try {
    loadRobotFile(file);
    FAIL() << bad.name << " loaded";
  } catch (const Error& e) {
    EXPECT_EQ(e.where().file, file.string());
    EXPECT_EQ(e.where().line, bad.line) << e.what();
    EXPECT_NE(e.message().find(bad.problem), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(file.string() + ":" + std::to_string(bad.line) + ": ", 0), 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(
    All, BadRobotFile,
    ::testing::Values(
        BadFile{"malformed-xml", 10, "malformed XML: <Module> is not closed"},
        BadFile{"no-joint", 10, "has no <Joint>"}, BadFile{"joint-not-a-number", 11, "\"one\" is not a whole number"},
        BadFile{"duplicate-joint", 10, "duplicate joint index 0 (first used at line 3)"},
        BadFile{"missing-joint", 10, "joint 1 is missing"},
        BadFile{"unknown-module", 7, "module 5, which does not exist"}, BadFile{"self-connection", 7, "its own module"},
        BadFile{"not-reciprocated", 7, "does not list that connection"},
        BadFile{"wrong-remote-connector", 7, "says its back connector is bolted to module 0's left"},
        BadFile{"two-tags-one-connector", 8, "two modules on one connector"},
        BadFile{"two-modules-claim-one-connector", 21, "two modules on one connector"},
        BadFile{"loop", 8, "closes a loop"}, BadFile{"disconnected", 17, "not connected: module(s) 2"},
        BadFile{"angle-not-multiple-of-90", 5, "45 is not a multiple of 90"},
        BadFile{"angle-not-a-number", 5, "\"ninety\" is not a number"},
        BadFile{"declared-rotation-contradicts", 7, "which give rotation 0"},
        BadFile{"orientations-cannot-mate", 7, "orientations contradict the connection"},
        BadFile{"faces-do-not-meet", 7, "orientations contradict the connection"},
        BadFile{"unknown-connector-tag", 7, "<top> is not a connector"},
        BadFile{"unknown-remote-connector", 7, "connector=\"side\" is not a connector"},
        BadFile{"rotation-out-of-range", 7, "must be 0, 1, 2 or 3"},
        BadFile{"orientation-undetermined", 19,
                "module 2 has no <Orientation> and nothing places it: its back connection to module 1 has no "
                "orientation attribute on either side"},
        BadFile{"derived-rotation-contradicts", 12, "module 1: 0 90 0, placed through line 6"},
        BadFile{"wrong-root", 2, "root element must be <ModularRobot>"}, BadFile{"no-modules", 2, "has no <Module>"},
        BadFile{"missing-connected-to", 7, "no connectedTo"}),
    [](const auto& info) { return hormodular::testing::testName(info.param.name); });

TEST(RobotFile, MissingFileIsAnError) {
  EXPECT_THROW(loadRobotFile(kSource / "tests/data/does-not-exist.xml"), Error);
}

TEST(RobotDescription, IsImmutableAndShared) {
  static_assert(!std::is_default_constructible_v<RobotDescription>);
  const RobotPtr robot = loadRobotFile(kSource / "robots/kusanagi-2.xml").robot;
  static_assert(std::is_const_v<std::remove_reference_t<decltype(*robot)>>);
  EXPECT_EQ(robot->module(1).usedConnectors(), 1);
}

}  // namespace
}  // namespace hormodular
