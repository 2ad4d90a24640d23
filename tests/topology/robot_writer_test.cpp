// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/robot_writer.hpp"

#include <gtest/gtest.h>

#include <regex>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/files.hpp"
#include "hormodular/topology/random_robot.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

class ShippedRobotWritten : public ::testing::TestWithParam<const char*> {};

// The shipped files are written in the house style: the writer gives them back byte for byte.
TEST_P(ShippedRobotWritten, IsTheShippedFile) {
  const auto file = kSource / "robots" / GetParam();
  const std::string text = readTextFile(file);
  std::smatch comment;
  ASSERT_TRUE(std::regex_search(text, comment, std::regex("<!-- (.*) -->")));
  const auto robot = loadRobotFile(file).robot;
  EXPECT_EQ(robotXml(*robot, {file.parent_path(), comment[1].str()}), text);
}

INSTANTIATE_TEST_SUITE_P(All, ShippedRobotWritten,
                         ::testing::Values("kusanagi-2.xml", "multidof-7-tripod.xml", "multidof-9-quad.xml",
                                           "multidof-11-2.xml"),
                         [](const auto& info) {
                           std::string name = std::filesystem::path(info.param).stem().string();
                           for (char& ch : name)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return name;
                         });

TEST(RobotWriter, PathsAreWrittenRelativeToTheNewFilesFolder) {
  const auto robot = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  const std::string xml = robotXml(*robot, {kSource / "tests/data/elsewhere", ""});
  EXPECT_NE(xml.find("<gaitTableFolder>../../../gaits/evolved</gaitTableFolder>"), std::string::npos) << xml;
  const auto reloaded = parseRobotXml(xml, "elsewhere.xml", kSource / "tests/data/elsewhere").robot;
  EXPECT_EQ(reloaded->gaitTableFolder(), robot->gaitTableFolder());
  EXPECT_EQ(reloaded->frequencyTable(), robot->frequencyTable());
}

TEST(RobotWriter, SeedFileKeepsItsSerialPortAndPaths) {
  const auto file = kSource / "tests/data/seed-kusanagi-2.xml";
  const auto robot = loadRobotFile(file).robot;
  const std::string xml = robotXml(*robot, {file.parent_path(), ""});
  EXPECT_NE(xml.find("<serialPort>/dev/ttyUSB0</serialPort>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<gaitTableFolder>../../data/gait tables/</gaitTableFolder>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<ModularRobot name=\"TestRobot\">"), std::string::npos) << xml;
}

TEST(RobotWriter, EscapesTextAndComments) {
  RobotDraft draft = snakeDraft(2);
  draft.name = "a <\"odd\"> & name";
  draft.serialPort = "/dev/tty&1";
  const std::string xml = robotXml(*RobotDescription::validate(draft), {"", "made -- by a test"});
  EXPECT_NE(xml.find("name=\"a &lt;&quot;odd&quot;&gt; &amp; name\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("<!-- made - - by a test -->"), std::string::npos) << xml;
  const auto reloaded = parseRobotXml(xml, "odd.xml", ".").robot;
  EXPECT_EQ(reloaded->name(), draft.name);
  EXPECT_EQ(reloaded->serialPort(), draft.serialPort);
}

TEST(RobotWriter, CompletedRandomTreesLoadBackIdentical) {
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const auto robot = randomTree(40, seed, cad::defaultModule());
    const std::string xml = robotXml(*robot);
    // Everything filled in: an orientation per module and a rotation on both sides of every
    // connection.
    const auto count = [&](const std::string& what) {
      int found = 0;
      for (size_t at = xml.find(what); at != std::string::npos; at = xml.find(what, at + 1)) ++found;
      return found;
    };
    EXPECT_EQ(count("<Orientation><Roll>"), 40);
    EXPECT_EQ(count("\" orientation=\""), 2 * 39);
    const auto reloaded = parseRobotXml(xml, "tree.xml", ".").robot;
    EXPECT_EQ(robotXml(*reloaded), xml);
    for (const auto& m : robot->modules()) EXPECT_EQ(reloaded->module(m.index).localId, m.localId);
  }
}

TEST(DraftOf, ValidatesBackToTheSameRobot) {
  const auto robot = loadRobotFile(kSource / "robots/multidof-11-2.xml").robot;
  const auto again = RobotDescription::validate(draftOf(*robot));
  EXPECT_EQ(robotXml(*again), robotXml(*robot));
  EXPECT_EQ(again->module(4).line, robot->module(4).line);
}

}  // namespace
}  // namespace hormodular
