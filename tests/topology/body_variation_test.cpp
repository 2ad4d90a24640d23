// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/body_variation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <queue>
#include <set>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/topology/module_overlap.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "hormodular/topology/robot_writer.hpp"

namespace hormodular {
namespace {

const ModuleShape& thesis() {
  return cad::defaultModule();
}
const ModuleShape& withoutSideConnectors() {
  return cad::simulatedModule("towerpro-sg90");
}

// Modules numbered breadth first from module 0, children in connector order.
bool numberedBreadthFirst(const RobotDescription& robot) {
  std::vector<bool> seen(static_cast<size_t>(robot.moduleCount()), false);
  std::queue<int> queue;
  queue.push(0);
  seen[0] = true;
  int next = 1;
  while (!queue.empty()) {
    const int m = queue.front();
    queue.pop();
    for (const auto& c : robot.module(m).connections)  // by connector code: front, right, back, left
      if (c && !seen[static_cast<size_t>(c->module)]) {
        if (c->module != next++) return false;
        seen[static_cast<size_t>(c->module)] = true;
        queue.push(c->module);
      }
  }
  return next == robot.moduleCount();
}

// Everything body_variation.hpp promises of a body.
void expectSoundBody(const RobotPtr& robot, const BodyLimits& limits, const ModuleShape& module) {
  ASSERT_NE(robot, nullptr);
  EXPECT_EQ(limits.violation(*robot, "the limits"), "");
  EXPECT_GE(robot->moduleCount(), limits.minModules);
  EXPECT_LE(robot->moduleCount(), limits.maxModules);
  EXPECT_LE(bodyDepth(*robot), limits.maxDepth);
  EXPECT_FALSE(findModuleOverlap(*robot, module).has_value()) << robotXml(*robot);
  EXPECT_TRUE(numberedBreadthFirst(*robot)) << robotXml(*robot);
  // Each connector bolts at most one module (the description keeps one per connector), each
  // connection is seen from both sides, and the connections make a tree.
  int ends = 0;
  for (const auto& m : robot->modules())
    for (const auto& c : m.connections) {
      if (!c) continue;
      ++ends;
      const auto& back = robot->module(c->module).at(c->remote);
      ASSERT_TRUE(back.has_value());
      EXPECT_EQ(back->module, m.index);
      EXPECT_EQ(back->remote, c->local);
      if (!module.sideConnectors) {
        EXPECT_TRUE(c->local == Connector::Front || c->local == Connector::Back);
      }
    }
  EXPECT_EQ(ends, 2 * (robot->moduleCount() - 1));
  const std::string xml = robotXml(*robot);
  const RobotPtr reread = parseRobotXml(xml, "child.xml", ".").robot;
  ASSERT_EQ(reread->moduleCount(), robot->moduleCount());
  for (int i = 0; i < robot->moduleCount(); ++i) {
    EXPECT_EQ(reread->module(i).orientation, robot->module(i).orientation);
    for (Connector c : kAllConnectors) {
      const auto& a = robot->module(i).at(c);
      const auto& b = reread->module(i).at(c);
      ASSERT_EQ(a.has_value(), b.has_value());
      if (a) {
        EXPECT_EQ(std::tie(a->module, a->remote, a->rotation), std::tie(b->module, b->remote, b->rotation));
      }
    }
  }
  EXPECT_EQ(robotXml(*reread), xml);
}

// A chain of `n` modules, the front of each bolted to the back of the next at `rotation`.
RobotPtr chain(int n, int rotation) {
  RobotDraft draft = snakeDraft(n);
  for (auto& m : draft.modules)
    for (auto& c : m.connections)
      if (c.declaredRotation) c.declaredRotation = rotation;
  return RobotDescription::validate(draft);
}

TEST(BodyVariation, RandomBodiesAreSoundAndUseEveryCountInTheRange) {
  const BodyLimits limits{2, 9, 4};
  std::set<int> counts;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    const RobotPtr body = randomBody(seed, limits, thesis(), "body");
    expectSoundBody(body, limits, thesis());
    EXPECT_EQ(body->name(), "body");
    counts.insert(body->moduleCount());
  }
  EXPECT_EQ(counts, (std::set<int>{2, 3, 4, 5, 6, 7, 8, 9}));
  for (std::uint64_t seed = 0; seed < 100; ++seed)
    expectSoundBody(randomBody(seed, {1, 7, 3}, withoutSideConnectors(), "small"), {1, 7, 3}, withoutSideConnectors());
}

TEST(BodyVariation, ARandomBodyThatCannotFitItsDepthIsAnError) {
  // Module 0 takes at most four modules, each of them three more: 12 modules need depth 2.
  EXPECT_THROW(randomBody(1, {12, 12, 1}, thesis(), "body"), Error);
  // Without side connectors a body is a chain: 1 + 2·depth modules at most.
  EXPECT_THROW(randomBody(1, {6, 6, 2}, withoutSideConnectors(), "body"), Error);
  expectSoundBody(randomBody(1, {5, 5, 2}, withoutSideConnectors(), "body"), {5, 5, 2}, withoutSideConnectors());
}

TEST(BodyVariation, ThousandsOfChildrenAreSoundBodies) {
  const BodyLimits limits{2, 12, 6};
  std::map<BodyOperator, int> used;
  for (std::uint64_t seed = 0; seed < 3000; ++seed) {
    const RobotPtr parent = randomBody(seed, limits, thesis(), "parent");
    const auto child = mutateBody(*parent, seed + 1, limits, thesis(), "child");
    ASSERT_TRUE(child.has_value()) << robotXml(*parent);
    EXPECT_NE(child->operation, BodyOperator::Crossover);
    ++used[child->operation];
    expectSoundBody(child->robot, limits, thesis());
    if (HasFatalFailure()) return;
  }
  for (BodyOperator op : kBodyMutations) EXPECT_GT(used[op], 500) << name(op);  // ~750 each
  for (std::uint64_t seed = 0; seed < 1000; ++seed) {
    const RobotPtr first = randomBody(2 * seed, limits, thesis(), "first");
    const RobotPtr second = randomBody(2 * seed + 1, limits, thesis(), "second");
    const auto child = crossoverBodies(*first, *second, seed, limits, thesis(), "child");
    ASSERT_TRUE(child.has_value()) << robotXml(*first) << robotXml(*second);
    EXPECT_EQ(child->operation, BodyOperator::Crossover);
    expectSoundBody(child->robot, limits, thesis());
    if (HasFatalFailure()) return;
  }
}

TEST(BodyVariation, ChildrenOfModulesWithoutSideConnectorsUseFrontAndBackOnly) {
  const BodyLimits limits{1, 8, 5};
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    const RobotPtr parent = randomBody(seed, limits, withoutSideConnectors(), "parent");
    if (const auto child = mutateBody(*parent, seed, limits, withoutSideConnectors(), "child"))
      expectSoundBody(child->robot, limits, withoutSideConnectors());
    const RobotPtr other = randomBody(seed + 1000, limits, withoutSideConnectors(), "other");
    if (const auto child = crossoverBodies(*parent, *other, seed, limits, withoutSideConnectors(), "child"))
      expectSoundBody(child->robot, limits, withoutSideConnectors());
    if (HasFatalFailure()) return;
  }
}

TEST(BodyVariation, TheSameSeedGivesTheSameChildAndSeedsDiffer) {
  const BodyLimits limits;
  EXPECT_EQ(robotXml(*randomBody(5, limits, thesis(), "b")), robotXml(*randomBody(5, limits, thesis(), "b")));
  const RobotPtr parent = randomBody(5, {8, 12, 12}, thesis(), "b");
  const RobotPtr other = randomBody(6, {8, 12, 12}, thesis(), "b");
  std::set<std::string> bodies, children, crossovers;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const auto child = mutateBody(*parent, seed, limits, thesis(), "c");
    ASSERT_TRUE(child.has_value());
    const auto again = mutateBody(*parent, seed, limits, thesis(), "c");
    EXPECT_EQ(robotXml(*child->robot), robotXml(*again->robot));
    EXPECT_EQ(child->operation, again->operation);
    const auto mixed = crossoverBodies(*parent, *other, seed, limits, thesis(), "c");
    ASSERT_TRUE(mixed.has_value());
    EXPECT_EQ(robotXml(*mixed->robot), robotXml(*crossoverBodies(*parent, *other, seed, limits, thesis(), "c")->robot));
    bodies.insert(robotXml(*randomBody(seed, limits, thesis(), "b")));
    children.insert(robotXml(*child->robot));
    crossovers.insert(robotXml(*mixed->robot));
  }
  EXPECT_GT(bodies.size(), 15U);
  EXPECT_GT(children.size(), 10U);
  EXPECT_GT(crossovers.size(), 5U);
}

std::optional<BodyChild> mutateBy(BodyOperator op, const RobotDescription& parent, std::uint64_t seed,
                                  const BodyLimits& limits = {}) {
  return mutateBody(parent, seed, limits, thesis(), parent.name(), {op});
}

TEST(BodyVariation, AddGivesOneModuleMoreAndRemoveFewer) {
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const RobotPtr parent = randomBody(seed, {2, 11, 12}, thesis(), "body");
    const auto added = mutateBy(BodyOperator::Add, *parent, seed);
    ASSERT_TRUE(added.has_value());
    EXPECT_EQ(added->operation, BodyOperator::Add);
    EXPECT_EQ(added->robot->moduleCount(), parent->moduleCount() + 1);
    const auto removed = mutateBy(BodyOperator::Remove, *parent, seed, {1, 12, 12});
    ASSERT_TRUE(removed.has_value());
    EXPECT_EQ(removed->operation, BodyOperator::Remove);
    EXPECT_LT(removed->robot->moduleCount(), parent->moduleCount());
    // Keeping the minimum: at most the modules above it go.
    if (const auto kept = mutateBy(BodyOperator::Remove, *parent, seed, {parent->moduleCount() - 1, 12, 12})) {
      EXPECT_EQ(kept->robot->moduleCount(), parent->moduleCount() - 1);
    }
  }
  // Only a leaf can go when one module may be lost: a snake loses its last module.
  const auto shorter = mutateBy(BodyOperator::Remove, *snake(5), 3, {4, 12, 12});
  ASSERT_TRUE(shorter.has_value());
  EXPECT_EQ(robotXml(*shorter->robot), robotXml(*RobotDescription::validate([] {
              RobotDraft d = snakeDraft(4);
              d.name = d.sourceFile = "snake-5";
              return d;
            }())));
}

TEST(BodyVariation, TurnChangesOneMatingRotationByAQuarter) {
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const RobotPtr parent = randomBody(seed, {2, 12, 12}, thesis(), "body");
    const auto turned = mutateBy(BodyOperator::Turn, *parent, seed);
    if (!turned) continue;  // every turn of this body overlaps
    ASSERT_EQ(turned->robot->moduleCount(), parent->moduleCount());
    int changed = 0;
    for (int i = 0; i < parent->moduleCount(); ++i)
      for (Connector c : kAllConnectors) {
        const auto& before = parent->module(i).at(c);
        const auto& after = turned->robot->module(i).at(c);
        ASSERT_EQ(before.has_value(), after.has_value());
        if (!before || before->module < i) continue;  // each connection once, from its parent's side
        EXPECT_EQ(std::tie(before->module, before->remote), std::tie(after->module, after->remote));
        if (before->rotation != after->rotation) {
          ++changed;
          EXPECT_EQ((after->rotation - before->rotation + 4) % 2, 1);  // ±1 quarter
        }
      }
    EXPECT_EQ(changed, 1) << robotXml(*parent) << robotXml(*turned->robot);
  }
}

TEST(BodyVariation, MoveKeepsTheModulesAndChangesTheTree) {
  int moved = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const RobotPtr parent = randomBody(seed, {2, 12, 12}, thesis(), "body");
    const auto child = mutateBy(BodyOperator::Move, *parent, seed);
    if (!child) continue;
    ++moved;
    EXPECT_EQ(child->operation, BodyOperator::Move);
    EXPECT_EQ(child->robot->moduleCount(), parent->moduleCount());
    EXPECT_NE(robotXml(*child->robot), robotXml(*parent));
  }
  EXPECT_GT(moved, 180);
  // A snake's tail moved elsewhere: the snake's only free connectors are its two ends'.
  const auto bent = mutateBy(BodyOperator::Move, *snake(2), 1);
  ASSERT_TRUE(bent.has_value());
  EXPECT_EQ(bent->robot->moduleCount(), 2);
  EXPECT_NE(robotXml(*bent->robot), robotXml(*snake(2)));
}

TEST(BodyVariation, CrossoverJoinsAPartOfEachParent) {
  // A straight chain (rotation 0 everywhere) and a twisted one (rotation 1): the child is module 0
  // and maybe more of the first, then a tail of the second.
  const RobotPtr straight = chain(6, 0), twisted = chain(6, 1);
  std::set<int> counts;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const auto child = crossoverBodies(*straight, *twisted, seed, {2, 12, 12}, thesis(), "child");
    ASSERT_TRUE(child.has_value());
    const RobotDescription& robot = *child->robot;
    counts.insert(robot.moduleCount());
    bool inSecond = false;
    for (int i = 0; i + 1 < robot.moduleCount(); ++i) {
      const auto& link = robot.module(i).at(Connector::Front);
      ASSERT_TRUE(link.has_value());
      EXPECT_EQ(link->module, i + 1);
      if (link->rotation == 1) inSecond = true;
      EXPECT_EQ(link->rotation, inSecond ? 1 : 0) << "module " << i;
    }
    EXPECT_TRUE(inSecond);
  }
  EXPECT_EQ(counts, (std::set<int>{2, 3, 4, 5, 6, 7, 8, 9, 10}));
}

TEST(BodyVariation, AChildLiesAsItsParentDoes) {
  // The tripod's module 0 is upside down (yaw 180): so is every child's.
  const RobotPtr tripod = loadRobotFile(HORMODULAR_SOURCE_DIR "/robots/multidof-7-tripod.xml").robot;
  const Orientation root = tripod->module(0).orientation;
  ASSERT_NE(root, Orientation{});
  const BodyLimits limits{2, 12, 12};
  for (BodyOperator op : kBodyMutations)
    for (std::uint64_t seed = 0; seed < 10; ++seed) {
      const auto child = mutateBody(*tripod, seed, limits, thesis(), "child", {op});
      ASSERT_TRUE(child.has_value()) << name(op);
      EXPECT_EQ(child->robot->module(0).orientation, root) << name(op);
      expectSoundBody(child->robot, limits, thesis());
      if (op == BodyOperator::Add) {  // every module of the parent lies as it did, the new one as it may
        std::multiset<std::string> before, after;
        for (const auto& m : tripod->modules()) before.insert(m.orientation.toString());
        for (const auto& m : child->robot->modules()) after.insert(m.orientation.toString());
        EXPECT_TRUE(std::includes(after.begin(), after.end(), before.begin(), before.end()));
      }
    }
  const auto mixed = crossoverBodies(*tripod, *snake(4), 1, limits, thesis(), "child");
  ASSERT_TRUE(mixed.has_value());
  EXPECT_EQ(mixed->robot->module(0).orientation, root);
}

TEST(BodyVariation, NoChildWhenNoneCanBe) {
  const RobotPtr one = snake(1);
  EXPECT_FALSE(mutateBody(*one, 1, {1, 1, 1}, thesis(), "c").has_value());
  EXPECT_FALSE(crossoverBodies(*one, *snake(4), 1, {}, thesis(), "c").has_value());
  EXPECT_FALSE(crossoverBodies(*snake(4), *one, 1, {}, thesis(), "c").has_value());
  // A one-module parent can only grow.
  const auto grown = mutateBody(*one, 1, {1, 2, 1}, thesis(), "c");
  ASSERT_TRUE(grown.has_value());
  EXPECT_EQ(grown->operation, BodyOperator::Add);
  EXPECT_FALSE(mutateBy(BodyOperator::Remove, *snake(3), 1, {3, 12, 12}).has_value());
  EXPECT_FALSE(mutateBy(BodyOperator::Add, *snake(3), 1, {1, 3, 12}).has_value());
  EXPECT_THROW(mutateBody(*one, 1, {}, thesis(), "c", {}), Error);
  EXPECT_THROW(mutateBody(*one, 1, {}, thesis(), "c", {BodyOperator::Crossover}), Error);
}

std::string errorOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(BodyLimits, RefuseImpossibleLimitsNamingTheContext) {
  EXPECT_NO_THROW(BodyLimits{}.validate("--modules"));
  EXPECT_NO_THROW((BodyLimits{1, 250, 250}.validate("--modules")));
  for (const BodyLimits& bad :
       {BodyLimits{3, 2, 5}, BodyLimits{0, 5, 5}, BodyLimits{1, 251, 5}, BodyLimits{-1, 2, 5}, BodyLimits{2, 5, 0}}) {
    const std::string message = errorOf([&] { bad.validate("--modules"); });
    EXPECT_EQ(message.rfind("--modules: ", 0), 0U) << message;
  }
  EXPECT_EQ(errorOf([] {
              BodyLimits{3, 2, 5}.validate("limits");
            }),
            "limits: the minimum module count 3 is above the maximum 2");
  EXPECT_EQ(errorOf([] {
              BodyLimits{2, 5, 0}.validate("max_depth");
            }),
            "max_depth: the maximum depth 0 is out of range (expected a whole number in [1, 250])");
  EXPECT_THROW(randomBody(1, {3, 2, 5}, thesis(), "b"), Error);
}

TEST(BodyLimits, SayWhyABodyIsOutside) {
  const BodyLimits limits{2, 4, 2};
  EXPECT_EQ(limits.violation(*snake(3), "--modules"), "");
  EXPECT_EQ(limits.violation(*snake(5), "--modules"), "5 modules, more than the 4 of --modules");
  EXPECT_EQ(limits.violation(*snake(1), "--modules"), "1 module, fewer than the 2 of --modules");
  EXPECT_EQ((BodyLimits{2, 4, 1}.violation(*snake(3), "the limits")),
            "depth 2, more than the maximum depth 1 of the limits");
}

TEST(BodyLimits, ModuleRangeReadsMinMaxOrOneCount) {
  BodyLimits limits;
  parseModuleRange("3:7", "--modules", limits);
  EXPECT_EQ(limits, (BodyLimits{3, 7, 12}));
  parseModuleRange("5", "--modules", limits);
  EXPECT_EQ(limits, (BodyLimits{5, 5, 12}));
  parseModuleRange("1:250", "--modules", limits);
  EXPECT_EQ(limits, (BodyLimits{1, 250, 12}));
  for (const char* bad : {"nan", "inf", "0", "-1", "1e300", "251", "3:2", "", "a:b", "1:2:3", "3:", ":3", "2.5",
                          "2:nan", "1:251", " 3", "3 :4"}) {
    BodyLimits untouched{2, 9, 4};
    const std::string message = errorOf([&] { parseModuleRange(bad, "--modules", untouched); });
    EXPECT_EQ(message.rfind("--modules: ", 0), 0U) << '"' << bad << "\": " << message;
    EXPECT_EQ(untouched, (BodyLimits{2, 9, 4})) << bad;
  }
  EXPECT_EQ(errorOf([] {
              BodyLimits l;
              parseModuleRange("3:2", "--modules", l);
            }),
            "--modules: \"3:2\": the minimum module count 3 is above the maximum 2 (expected MIN:MAX with MIN <= MAX)");
  EXPECT_EQ(errorOf([] {
              BodyLimits l;
              parseModuleRange("", "--modules", l);
            }),
            "--modules: \"\" is not of the form MIN:MAX or N");
}

TEST(BodyOperators, HaveNamesThatReadBack) {
  for (BodyOperator op :
       {BodyOperator::Add, BodyOperator::Remove, BodyOperator::Turn, BodyOperator::Move, BodyOperator::Crossover})
    EXPECT_EQ(parseBodyOperator(std::string(name(op)), "--operators"), op);
  EXPECT_EQ(name(BodyOperator::Turn), "turn");
  EXPECT_EQ(errorOf([] { parseBodyOperator("grow", "--operators"); }),
            "--operators: \"grow\" is not a body operator (known: add, remove, turn, move or crossover)");
  EXPECT_THROW(parseBodyOperator("Add", "--operators"), Error);
}

TEST(BodyShape, DepthAndLimbs) {
  EXPECT_EQ(bodyDepth(*snake(1)), 0);
  EXPECT_EQ(limbCount(*snake(1)), 0);
  EXPECT_EQ(bodyDepth(*snake(5)), 4);
  EXPECT_EQ(limbCount(*snake(5)), 2);
  // Module 0 with a module on each of its four connectors.
  RobotDraft star = snakeDraft(5);
  for (auto& m : star.modules) m.connections.clear();
  int child = 1;
  for (Connector c : kAllConnectors) {
    star.modules[0].connections.push_back({c, child, Connector::Back, 0, 0});
    star.modules[static_cast<size_t>(child)].connections.push_back({Connector::Back, 0, c, std::nullopt, 0});
    ++child;
  }
  const RobotPtr robot = RobotDescription::validate(star);
  EXPECT_EQ(bodyDepth(*robot), 1);
  EXPECT_EQ(limbCount(*robot), 4);
}

}  // namespace
}  // namespace hormodular
