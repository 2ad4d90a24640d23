// SPDX-License-Identifier: GPL-3.0-or-later
// The validity check "no two module boxes overlap at rest" (hormodular/topology/module_overlap.hpp):
// hand cases, every shipped robot and fixture, and thousands of random trees against a brute-force
// check of the boxes' corners.
#include "hormodular/topology/module_overlap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <queue>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/error.hpp"
#include "hormodular/portable_random.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "topology/placement.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

const ModuleShape& thesis() {
  return cad::defaultModule();
}

RobotPtr chain(const std::vector<std::tuple<Connector, Connector, int>>& links, const std::string& name = "hand") {
  RobotDraft draft;
  draft.name = name;
  draft.sourceFile = name + ".xml";
  draft.modules.resize(links.size() + 1);
  for (size_t i = 0; i < draft.modules.size(); ++i) {
    draft.modules[i].index = static_cast<int>(i);
    draft.modules[i].line = static_cast<int>(10 * (i + 1));
  }
  for (size_t i = 0; i < links.size(); ++i) {
    const auto [local, remote, rotation] = links[i];
    draft.modules[i].connections.push_back({local, static_cast<int>(i + 1), remote, rotation, 0});
    draft.modules[i + 1].connections.push_back({remote, static_cast<int>(i), local, std::nullopt, 0});
  }
  return RobotDescription::validate(draft);
}

TEST(ModuleOverlap, SixModulesCurledRightToBackPutModule4OnModule0) {
  // Each right -> back turns the chain a quarter turn in the plane: modules 0..3 make a square and
  // module 4 comes back onto module 0.
  std::vector<std::tuple<Connector, Connector, int>> curl(5, {Connector::Right, Connector::Back, 0});
  const RobotPtr robot = chain(curl);
  const auto overlap = findModuleOverlap(*robot, thesis());
  ASSERT_TRUE(overlap);
  EXPECT_EQ(overlap->module, 0);
  EXPECT_EQ(overlap->other, 4);
  EXPECT_NEAR(overlap->depth, thesis().width, 1e-9);  // the same place: overlapping by a whole width
  try {
    requireModulesApart(*robot, thesis());
    FAIL() << "the curled chain was accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "hand.xml:50: modules 0 and 4 overlap at rest (by 55 mm, thesis modules): no real robot can be "
                 "bolted together like this; change a connection or its orientation (the mating rotation)");
  }
  // Four of them, the square alone, touch at faces without overlapping.
  curl.resize(3);
  EXPECT_FALSE(findModuleOverlap(*chain(curl), thesis()));
}

TEST(ModuleOverlap, ModulesThatTouchAtAConnectorAreApart) {
  for (int rotation = 0; rotation < 4; ++rotation) {
    EXPECT_FALSE(findModuleOverlap(*chain({{Connector::Front, Connector::Back, rotation}}), thesis()));
    EXPECT_FALSE(findModuleOverlap(*chain({{Connector::Right, Connector::Front, rotation}}), thesis()));
    EXPECT_FALSE(findModuleOverlap(*chain({{Connector::Back, Connector::Back, rotation}}), thesis()));
  }
  EXPECT_NO_THROW(requireModulesApart(*snake(30), thesis()));
}

TEST(ModuleOverlap, ATeeIsApart) {
  // A tee: a body with modules on its left, right and back.
  RobotDraft tee;
  tee.name = tee.sourceFile = "tee";
  tee.modules.resize(4);
  for (int i = 0; i < 4; ++i) tee.modules[static_cast<size_t>(i)].index = i;
  const std::array<Connector, 3> sides{Connector::Left, Connector::Right, Connector::Back};
  for (int i = 1; i < 4; ++i) {
    tee.modules[0].connections.push_back({sides[static_cast<size_t>(i - 1)], i, Connector::Back, 0, 0});
    tee.modules[static_cast<size_t>(i)].connections.push_back(
        {Connector::Back, 0, sides[static_cast<size_t>(i - 1)], std::nullopt, 0});
  }
  EXPECT_FALSE(findModuleOverlap(*RobotDescription::validate(tee), thesis()));
}

// The boxes' corners in the world, placed through the connections with matedFrame, and their
// overlap as intervals of the corners' extremes: another computation of what the check decides.
struct Box {
  Vec3 low, high;
};

std::vector<Box> cornerBoxes(const RobotDescription& robot, const ModuleShape& module) {
  const auto n = static_cast<size_t>(robot.moduleCount());
  std::vector<Frame> frames(n);
  std::vector<bool> seen(n, false);
  seen[0] = true;
  std::queue<int> queue;
  queue.push(0);
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop();
    for (const auto& c : robot.module(i).connections)
      if (c && !seen[static_cast<size_t>(c->module)]) {
        seen[static_cast<size_t>(c->module)] = true;
        frames[static_cast<size_t>(c->module)] =
            frames[static_cast<size_t>(i)] * matedFrame(module, c->local, c->remote, c->rotation);
        queue.push(c->module);
      }
  }
  std::vector<Box> boxes;
  for (const Frame& f : frames) {
    Box box{{1e9, 1e9, 1e9}, {-1e9, -1e9, -1e9}};
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 p = f.apply({(corner & 1 ? 0.5 : -0.5) * module.width, (corner & 2 ? 0.5 : -0.5) * module.length,
                              (corner & 4 ? 0.5 : -0.5) * module.height});
      for (size_t d = 0; d < 3; ++d) {
        box.low[d] = std::min(box.low[d], p[d]);
        box.high[d] = std::max(box.high[d], p[d]);
      }
    }
    boxes.push_back(box);
  }
  return boxes;
}

bool bruteForceOverlap(const RobotDescription& robot, const ModuleShape& module) {
  const auto boxes = cornerBoxes(robot, module);
  for (size_t a = 0; a < boxes.size(); ++a)
    for (size_t b = a + 1; b < boxes.size(); ++b) {
      bool apart = false;
      for (size_t d = 0; d < 3; ++d)
        apart = apart || std::min(boxes[a].high[d], boxes[b].high[d]) - std::max(boxes[a].low[d], boxes[b].low[d]) <=
                             kModuleTouchingTolerance;
      if (!apart) return true;
    }
  return false;
}

// A tree bolted at random without looking where the modules go: many of them overlap.
RobotPtr carelessTree(int modules, std::uint64_t seed) {
  PortableRandom random(seed);
  RobotDraft draft;
  draft.name = draft.sourceFile = "careless";
  draft.modules.resize(static_cast<size_t>(modules));
  std::vector<std::array<bool, kConnectorCount>> used(static_cast<size_t>(modules), {false, false, false, false});
  for (int i = 0; i < modules; ++i) draft.modules[static_cast<size_t>(i)].index = i;
  for (int child = 1; child < modules; ++child) {
    for (;;) {
      const int parent = random.below(child);
      const Connector local = *connectorFromCode(random.below(kConnectorCount));
      if (used[static_cast<size_t>(parent)][code(local)]) continue;
      const Connector remote = *connectorFromCode(random.below(kConnectorCount));
      const int rotation = random.below(kRotationCount);
      used[static_cast<size_t>(parent)][code(local)] = used[static_cast<size_t>(child)][code(remote)] = true;
      draft.modules[static_cast<size_t>(parent)].connections.push_back({local, child, remote, rotation, 0});
      draft.modules[static_cast<size_t>(child)].connections.push_back({remote, parent, local, std::nullopt, 0});
      break;
    }
  }
  return RobotDescription::validate(draft);
}

TEST(ModuleOverlap, AgreesWithTheBoxesCornersOnThousandsOfCarelessTrees) {
  int overlapping = 0;
  for (const std::string name : {"thesis", "futaba-s3003"}) {
    const ModuleShape& module = cad::simulatedModule(name);
    for (std::uint64_t seed = 0; seed < 2000; ++seed) {
      const RobotPtr robot = carelessTree(2 + static_cast<int>(seed % 12), seed);
      const bool found = findModuleOverlap(*robot, module).has_value();
      ASSERT_EQ(found, bruteForceOverlap(*robot, module)) << name << " seed " << seed;
      overlapping += found;
    }
  }
  EXPECT_GT(overlapping, 400);  // both answers are exercised
  EXPECT_LT(overlapping, 3600);
}

TEST(ModuleOverlap, NoRandomTreeOverlaps) {
  for (std::uint64_t seed = 0; seed < 3000; ++seed) {
    const RobotPtr robot = randomTree(2 + static_cast<int>(seed % 40), seed, thesis());
    ASSERT_FALSE(bruteForceOverlap(*robot, thesis())) << "seed " << seed;
    ASSERT_NO_THROW(requireModulesApart(*robot, thesis())) << "seed " << seed;
  }
}

TEST(ModuleOverlap, EveryShippedRobotAndFixtureIsApart) {
  int checked = 0;
  for (const auto& folder : {kSource / "robots", kSource / "tests" / "data"})
    for (const auto& entry : std::filesystem::recursive_directory_iterator(folder)) {
      if (entry.path().extension() != ".xml" || entry.path().filename().string().starts_with("bad-")) continue;
      LoadedRobot loaded;
      try {
        loaded = loadRobotFile(entry.path());
      } catch (const Error&) {
        continue;  // not a robot file
      }
      for (const std::string name : {"thesis", "futaba-s3003"})
        EXPECT_FALSE(findModuleOverlap(*loaded.robot, cad::simulatedModule(name))) << entry.path() << " " << name;
      ++checked;
    }
  EXPECT_GE(checked, 8);
}

}  // namespace
}  // namespace hormodular
