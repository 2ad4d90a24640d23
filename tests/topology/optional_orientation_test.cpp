// SPDX-License-Identifier: GPL-3.0-or-later
// Robot files may leave out module orientations and connection rotations where the rest of the
// file determines them (docs/spec.md §3.1): the shipped robots, stripped, must come back exactly.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <regex>

#include "hormodular/files.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;
const char* const kShippedRobots[] = {"kusanagi-2.xml", "multidof-7-tripod.xml", "multidof-9-quad.xml",
                                      "multidof-11-2.xml"};

// Applies `edit(moduleIndex, moduleText)` to every <Module>...</Module> block of a robot file.
std::string editModules(const std::string& xml, const std::function<std::string(int, std::string)>& edit) {
  static const std::regex module(R"(<Module>[\s\S]*?</Module>)");
  static const std::regex joint(R"(<Joint>\s*(\d+)\s*</Joint>)");
  std::string out;
  auto last = xml.cbegin();
  for (std::sregex_iterator it(xml.begin(), xml.end(), module), end; it != end; ++it) {
    out.append(last, (*it)[0].first);
    std::string text = it->str();
    std::smatch index;
    EXPECT_TRUE(std::regex_search(text, index, joint)) << text;
    out += edit(std::stoi(index[1].str()), text);
    last = (*it)[0].second;
  }
  out.append(last, xml.cend());
  return out;
}

std::string withoutOrientation(const std::string& moduleText) {
  static const std::regex orientation(R"(\s*<Orientation>[\s\S]*?</Orientation>)");
  return std::regex_replace(moduleText, orientation, "");
}

// Drops the orientation attribute of the connections that go to a module with a higher (or, with
// `towardsHigher` false, lower) index: only one side of every connection keeps its rotation.
std::string withOneSidedRotations(int module, const std::string& moduleText, bool towardsHigher) {
  static const std::regex connection(R"re(connectedTo="(\d+)"([^>]*?) orientation="\d")re");
  std::string out;
  auto last = moduleText.cbegin();
  for (std::sregex_iterator it(moduleText.begin(), moduleText.end(), connection), end; it != end; ++it) {
    const int remote = std::stoi((*it)[1].str());
    out.append(last, (*it)[0].first);
    out += (remote > module) == towardsHigher ? "connectedTo=\"" + (*it)[1].str() + "\"" + (*it)[2].str() : it->str();
    last = (*it)[0].second;
  }
  out.append(last, moduleText.cend());
  return out;
}

RobotPtr parse(const std::string& xml) {
  return parseRobotXml(xml, "stripped.xml", kSource / "robots").robot;
}

void expectSameRobot(const RobotDescription& expected, const RobotDescription& actual, bool sameOrientations) {
  ASSERT_EQ(expected.moduleCount(), actual.moduleCount());
  for (const auto& m : expected.modules()) {
    const auto& other = actual.module(m.index);
    if (sameOrientations) {
      EXPECT_EQ(m.orientation, other.orientation) << "module " << m.index;
    }
    EXPECT_EQ(m.localId, other.localId) << "module " << m.index;
    for (Connector c : kAllConnectors) {
      ASSERT_EQ(m.at(c).has_value(), other.at(c).has_value());
      if (m.at(c)) {
        EXPECT_EQ(m.at(c)->rotation, other.at(c)->rotation) << "module " << m.index << " " << name(c);
      }
    }
  }
}

class ShippedRobotStripped : public ::testing::TestWithParam<const char*> {
 protected:
  std::string xml() const { return readTextFile(kSource / "robots" / GetParam()); }
  RobotPtr shipped() const { return loadRobotFile(kSource / "robots" / GetParam()).robot; }
};

TEST_P(ShippedRobotStripped, OnlyModuleZerosOrientationGivesBackEveryOrientation) {
  const auto stripped = editModules(xml(), [](int i, std::string m) { return i == 0 ? m : withoutOrientation(m); });
  ASSERT_EQ(stripped.find("<Orientation>", stripped.find("<Orientation>") + 1), std::string::npos);
  expectSameRobot(*shipped(), *parse(stripped), true);
}

TEST_P(ShippedRobotStripped, NoOrientationAtAllGivesTheSameLocalIds) {
  const auto stripped = editModules(xml(), [](int, std::string m) { return withoutOrientation(m); });
  const auto robot = parse(stripped);
  const auto original = shipped();
  EXPECT_EQ(robot->module(0).orientation, (Orientation{0, 0, 0}));
  expectSameRobot(*original, *robot, false);
  // The whole robot is turned by module 0's orientation, nothing else.
  const Rotation turn = original->module(0).orientation.rotation().transposed();
  for (const auto& m : original->modules())
    EXPECT_EQ(robot->module(m.index).orientation.rotation(), turn * m.orientation.rotation()) << m.index;
}

TEST_P(ShippedRobotStripped, RotationsOnOneSideOnlyAreEnough) {
  for (bool towardsHigher : {true, false}) {
    const auto stripped = editModules(xml(), [&](int i, std::string m) {
      return withOneSidedRotations(i, i == 0 ? m : withoutOrientation(m), towardsHigher);
    });
    expectSameRobot(*shipped(), *parse(stripped), true);
  }
}

TEST_P(ShippedRobotStripped, OrientationsAloneDetermineTheRotations) {
  static const std::regex rotation(R"( orientation="\d")");
  const auto stripped = std::regex_replace(xml(), rotation, "");
  ASSERT_EQ(stripped.find("orientation=\""), std::string::npos);
  expectSameRobot(*shipped(), *parse(stripped), true);
}

TEST_P(ShippedRobotStripped, ALastModulesOrientationPlacesTheOthers) {
  const int last = shipped()->moduleCount() - 1;
  const auto stripped = editModules(xml(), [&](int i, std::string m) { return i == last ? m : withoutOrientation(m); });
  expectSameRobot(*shipped(), *parse(stripped), true);
}

INSTANTIATE_TEST_SUITE_P(All, ShippedRobotStripped, ::testing::ValuesIn(kShippedRobots), [](const auto& info) {
  std::string name = std::filesystem::path(info.param).stem().string();
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name;
});

const char* const kTwoModules = R"(<ModularRobot name="Two">
  <Module>
    <Joint>0</Joint>
    <Connections><front connectedTo="1" connector="back" orientation="0"/></Connections>
  </Module>
  <Module>
    <Joint>1</Joint>
    <Orientation><Roll>0</Roll><Pitch>0</Pitch><Yaw>180</Yaw></Orientation>
    <Connections><back connectedTo="0" connector="front"/></Connections>
  </Module>
</ModularRobot>)";

TEST(OptionalOrientation, AModuleIsPlacedFromAGivenNeighbourNotByDefault) {
  const auto robot = parseRobotXml(kTwoModules, "two.xml", ".").robot;
  EXPECT_EQ(robot->module(0).orientation, (Orientation{0, 0, 180}));
  EXPECT_EQ(robot->module(1).at(Connector::Back)->rotation, 0);
  EXPECT_EQ(robot->module(0).localId.value(), 83506u);
}

TEST(OptionalOrientation, TheReadmesNewRobotLoadsAsTheReadmeSays) {
  const auto file = kSource / "tests/data/minimal-robot.xml";
  const auto robot = loadRobotFile(file).robot;
  EXPECT_EQ(robot->module(0).orientation, (Orientation{0, 0, 0}));
  EXPECT_EQ(robot->module(1).orientation, (Orientation{0, 0, 0}));
  EXPECT_EQ(robot->module(2).orientation, (Orientation{-90, 0, 90}));
  EXPECT_EQ(robot->module(2).at(Connector::Back)->rotation, 3);
  EXPECT_NE(readTextFile(kSource / "docs/files.md").find("```xml\n" + readTextFile(file) + "```\n"), std::string::npos)
      << "docs/files.md: its \"Writing a new robot\" example differs from " << file;
}

TEST(OptionalOrientation, ADraftWithoutOrientationsIsPlacedAsTheFileWouldBe) {
  RobotDraft draft;
  draft.sourceFile = "code";
  draft.modules.resize(3);
  for (int i = 0; i < 3; ++i) draft.modules[static_cast<size_t>(i)].index = i;
  // 0.left -> 1.back r1, 1.front -> 2.back r3 (the rotation only on module 2's side).
  draft.modules[0].connections.push_back({Connector::Left, 1, Connector::Back, 1, 0});
  draft.modules[1].connections.push_back({Connector::Back, 0, Connector::Left, std::nullopt, 0});
  draft.modules[1].connections.push_back({Connector::Front, 2, Connector::Back, std::nullopt, 0});
  draft.modules[2].connections.push_back({Connector::Back, 1, Connector::Front, 3, 0});
  const auto robot = RobotDescription::validate(draft);
  const Rotation r1 = matingRotation(Connector::Left, Connector::Back, 1);
  EXPECT_EQ(robot->module(1).orientation.rotation(), r1);
  EXPECT_EQ(robot->module(2).orientation.rotation(),
            r1 * matingRotation(Connector::Back, Connector::Front, 3).transposed());
  EXPECT_EQ(robot->module(2).at(Connector::Back)->rotation, 3);
  EXPECT_EQ(*relativeRotation(Connector::Front, robot->module(1).orientation, robot->module(2).orientation),
            robot->module(1).at(Connector::Front)->rotation);
}

TEST(OptionalOrientation, GivenOrientationsThatDisagreeWithADerivedOneAreAnError) {
  // Module 1 is placed from module 0 (0 0 0, front -> back r0): 0 0 0; module 2 says 0 0 180 but
  // is bolted front-to-back to module 1 with rotation 0.
  const char* xml = R"(<ModularRobot name="Three">
  <Module><Joint>0</Joint><Orientation><Roll>0</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections><front connectedTo="1" connector="back" orientation="0"/></Connections></Module>
  <Module><Joint>1</Joint>
    <Connections><back connectedTo="0" connector="front"/><front connectedTo="2" connector="back"/></Connections></Module>
  <Module><Joint>2</Joint><Orientation><Roll>0</Roll><Pitch>0</Pitch><Yaw>180</Yaw></Orientation>
    <Connections><back connectedTo="1" connector="front" orientation="0"/></Connections></Module>
</ModularRobot>)";
  try {
    parseRobotXml(xml, "three.xml", ".");
    FAIL() << "loaded";
  } catch (const Error& e) {
    EXPECT_EQ(e.where().file, "three.xml");
    EXPECT_NE(e.message().find("orientations contradict the connection"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("placed through line"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hormodular
