// SPDX-License-Identifier: GPL-3.0-or-later
// The module rule's inputs (issue 37): what each module works out from the hormones (its status's
// rulePlace once the tree protocol has settled) is what the robot file says (rulePlacesOf), on
// every shipped robot and on random trees, rooted at the tree's centre.
#include "hormodular/gait/rule_places.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "error_text.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/topology/random_robot.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

std::string placeText(const RulePlace& p) {
  std::string text = std::string(p.root ? "root" : "child") + ", " + std::to_string(p.children) +
                     " children, subtree " + std::to_string(p.subtreeHeight) + ", rest " + std::to_string(p.restHeight);
  if (p.parentConnector) text += ", from " + std::string(name(*p.parentConnector));
  if (p.ownConnector) text += " by " + std::string(name(*p.ownConnector));
  return text + ", rotation " + std::to_string(p.rotation) + ", orientation " + p.orientation.toString();
}

// The places the modules found from their hormones equal the robot description's, rooted where
// the protocol rooted the tree: at its centre (one of its two centres).
void expectHormonesGiveTheFilesPlaces(const RobotPtr& robot, const TransportSettings& transport = {}) {
  const ProtocolOutcome outcome = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr}, transport);
  ASSERT_EQ(outcome.heads.size(), 1u);
  const int root = outcome.heads[0];
  const std::vector<int> centres = treeCentres(*robot);
  ASSERT_GE(centres.size(), 1u);
  ASSERT_LE(centres.size(), 2u);
  EXPECT_NE(std::find(centres.begin(), centres.end(), root), centres.end()) << "the root is a centre";
  const std::vector<RulePlace> places = rulePlacesOf(*robot, root);
  ASSERT_EQ(places.size(), outcome.modules.size());
  for (size_t i = 0; i < places.size(); ++i) {
    const auto& found = outcome.modules[i].rulePlace;
    ASSERT_TRUE(found.has_value()) << "module " << i << " found no place";
    EXPECT_EQ(*found, places[i]) << "module " << i << "\n  hormones: " << placeText(*found)
                                 << "\n  file:     " << placeText(places[i]);
    EXPECT_EQ(ruleInputs(*found), ruleInputs(places[i])) << "module " << i;
  }
}

TEST(RulePlaces, EveryShippedRobotsModulesFindWhatItsFileSays) {
  int robots = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kSource / "robots")) {
    if (entry.path().extension() != ".xml") continue;
    SCOPED_TRACE(entry.path().filename().string());
    expectHormonesGiveTheFilesPlaces(loadRobotFile(entry.path()).robot);
    ++robots;
  }
  EXPECT_GE(robots, 6);
}

// generate-robot --tree N --seed S makes these trees.
TEST(RulePlaces, RandomTreesModulesFindWhatTheirDescriptionSays) {
  for (int modules : {1, 2, 3, 5, 8, 13, 21, 40})
    for (std::uint64_t seed : {1, 2, 3}) {
      SCOPED_TRACE(std::to_string(modules) + " modules, seed " + std::to_string(seed));
      expectHormonesGiveTheFilesPlaces(randomTree(modules, seed, cad::defaultModule()));
    }
  for (int modules : {2, 7, 10}) {
    SCOPED_TRACE("snake of " + std::to_string(modules));
    expectHormonesGiveTheFilesPlaces(snake(modules));
  }
}

// Lost, duplicated and late hormones delay the places but do not change them.
TEST(RulePlaces, ALossyTransportEndsWithTheSamePlaces) {
  TransportSettings transport;
  transport.loss = 0.2;
  transport.duplicate = 0.1;
  transport.latencyMs = 30;
  transport.driftPpm = 5000;
  transport.seed = 5;
  expectHormonesGiveTheFilesPlaces(randomTree(12, 7, cad::defaultModule()), transport);
}

// A snake of five, front of module i bolted to the back of module i + 1: module 2 is its centre.
TEST(RulePlaces, ASnakeOfFiveByHand) {
  const RobotPtr five = snake(5);
  EXPECT_EQ(treeCentres(*five), std::vector<int>{2});
  EXPECT_EQ(treeCentres(*snake(4)), (std::vector<int>{1, 2}));
  EXPECT_EQ(treeCentres(*snake(1)), std::vector<int>{0});
  const std::vector<RulePlace> places = rulePlacesOf(*five, 2);
  ASSERT_EQ(places.size(), 5u);
  const RulePlace& root = places[2];
  EXPECT_TRUE(root.root);
  EXPECT_EQ(root.children, 2);
  EXPECT_EQ(root.subtreeHeight, 2);
  EXPECT_EQ(root.restHeight, 0);
  EXPECT_FALSE(root.parentConnector.has_value());
  EXPECT_FALSE(root.ownConnector.has_value());
  // Towards module 0: each hangs by its front from its parent's back.
  for (int i : {0, 1}) {
    EXPECT_FALSE(places[i].root);
    EXPECT_EQ(places[i].parentConnector, Connector::Back) << i;
    EXPECT_EQ(places[i].ownConnector, Connector::Front) << i;
    EXPECT_EQ(places[i].rotation, 0);
  }
  for (int i : {3, 4}) {
    EXPECT_EQ(places[i].parentConnector, Connector::Front) << i;
    EXPECT_EQ(places[i].ownConnector, Connector::Back) << i;
  }
  EXPECT_EQ(places[1].children, 1);
  EXPECT_EQ(places[1].subtreeHeight, 1);
  EXPECT_EQ(places[1].restHeight, 3);  // 1 → 2 → 3 → 4
  EXPECT_EQ(places[0].children, 0);
  EXPECT_EQ(places[0].subtreeHeight, 0);
  EXPECT_EQ(places[0].restHeight, 4);
  EXPECT_EQ(places[4].restHeight, 4);
  // Rooted elsewhere (not the protocol's root, but a tree all the same): module 0's subtree is the snake.
  const std::vector<RulePlace> fromEnd = rulePlacesOf(*five, 0);
  EXPECT_EQ(fromEnd[0].subtreeHeight, 4);
  EXPECT_EQ(fromEnd[0].children, 1);
  EXPECT_EQ(fromEnd[4].restHeight, 4);
  EXPECT_EQ(fromEnd[2].subtreeHeight, 2);
  EXPECT_EQ(fromEnd[2].restHeight, 2);
  EXPECT_EQ(testing::errorOf([&] { rulePlacesOf(*five, 5); }),
            "rule places: the root 5 is not a module of " + five->name() + " (0 to 4)");
}

}  // namespace
}  // namespace hormodular
