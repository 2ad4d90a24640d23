// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/protocol.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <set>

#include "error_text.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/keyed_gait.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "test_names.hpp"

namespace hormodular {
namespace {

using hormodular::testing::errorOf;

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

RobotPtr robot(const std::string& file) {
  return loadRobotFile(kSource / "robots" / file).robot;
}

ModuleProgramSetup thesis(std::shared_ptr<const GaitLibrary> gaits) {
  return {Protocol::thesis(), std::move(gaits)};
}

std::shared_ptr<const GaitLibrary> thesisGaits() {
  return std::make_shared<GaitLibrary>(readGaitLibrary(kSource / "gaits/thesis", {}, nullptr));
}

struct Expected {
  const char* file;
  int configuration;
  int head;
  long discoverySteps;
  std::vector<std::uint32_t> keys;  // by module index
};

// Keys derived by hand: non-legs use their local ID (see tests/topology/robot_file_test.cpp);
// legs use 17^4 + discriminator, the discriminator being the head connector the limb hangs from
// (tripod, quad) or the shoulder's (2/3 right/left of 31466, 0/1 of 70056) in MultiDof-11-2: the
// order of the seed's vectorToTable.m and gait table, docs/spec.md §5.
constexpr std::uint32_t kLegBase = 83521;
const Expected kRobots[] = {
    {"multidof-7-tripod.xml", 1, 0, 4, {31466, 80628, 80339, 80917, kLegBase + 2, kLegBase + 1, kLegBase + 3}},
    {"multidof-9-quad.xml",
     2,
     0,
     4,
     {31464, 80628, 80339, 80917, kLegBase + 2, kLegBase + 1, kLegBase + 3, 80050, kLegBase + 0}},
    {"multidof-11-2.xml",
     0,
     1,
     6,
     {31466, 80628, 80339, 80917, 70056, 82651, 83229, kLegBase + 2, kLegBase + 3, kLegBase + 0, kLegBase + 1}},
};

class EachRobot : public ::testing::TestWithParam<Expected> {};

TEST_P(EachRobot, EveryModuleEndsWithTheRightKeyAndDiscoveryTakesTheThesisSteps) {
  const Expected& e = GetParam();
  const auto r = robot(e.file);
  HormoneController controller(r, thesis(thesisGaits()));
  for (long k = 0; k < 12; ++k) {
    controller.communicate(k, ControlTick{}, RobotSensors{});
    controller.deliver(k);
  }
  ASSERT_EQ(controller.moduleCount(), e.keys.size());
  for (size_t i = 0; i < e.keys.size(); ++i) {
    const ModuleStatus m = controller.status(i);
    EXPECT_EQ(m.key, e.keys[i]) << "module " << i;
    EXPECT_EQ(m.configuration, e.configuration) << "module " << i;
    EXPECT_EQ(m.isHead, static_cast<int>(i) == e.head) << "module " << i;
    EXPECT_EQ(m.localId->value(), r->module(static_cast<int>(i)).localId.value());
  }
  EXPECT_EQ(controller.localIdsKnownStep(), 1);
  EXPECT_EQ(controller.discoverySteps(), e.discoverySteps);
  EXPECT_EQ(controller.discoveryCompleteStep(), 1 + e.discoverySteps);
}

TEST_P(EachRobot, HormonesTravelOnlyBetweenBoltedConnectors) {
  const auto r = robot(GetParam().file);
  HormoneController controller(r, thesis(nullptr));
  std::set<std::string> types;
  long delivered = 0;
  controller.onDelivery([&](const DeliveredHormone& d) {
    const auto& connection = r->module(d.fromModule).at(d.fromConnector);
    ASSERT_TRUE(connection.has_value());
    EXPECT_EQ(connection->module, d.toModule);
    EXPECT_EQ(connection->remote, d.toConnector);
    EXPECT_EQ(d.hormone.source, d.fromConnector);
    types.insert(typeName(d.hormone));
    ++delivered;
  });
  for (long k = 0; k < 8; ++k) {
    controller.communicate(k, ControlTick{}, RobotSensors{});
    controller.deliver(k);
  }
  EXPECT_EQ(types, (std::set<std::string>{"ping", "leg", "head"}));
  EXPECT_GT(delivered, 0);
}

INSTANTIATE_TEST_SUITE_P(Thesis, EachRobot, ::testing::ValuesIn(kRobots),
                         [](const auto& info) { return hormodular::testing::testName(info.param.file); });

TEST(Protocol, DryRunGivesTheSameKeysAsTheController) {
  const auto outcome = runProtocolDry(robot("multidof-11-2.xml"), thesis(nullptr));
  EXPECT_EQ(outcome.configuration, protocol::kMultiDof11);
  EXPECT_EQ(outcome.headModule, 1);
  EXPECT_EQ(outcome.modules[9].key, kLegBase + 0);
  EXPECT_EQ(outcome.modules[7].key, 83523u);  // leg 7 hangs on the right of the shoulder 31466
  EXPECT_EQ(outcome.modules[4].role, ModuleRole::Shoulder);
  EXPECT_EQ(outcome.modules[2].role, ModuleRole::Limb);
  EXPECT_EQ(outcome.modules[9].role, ModuleRole::Leg);
}

TEST(Protocol, ModulesHoldStillUntilTheyHaveParameters) {
  const auto r = robot("multidof-7-tripod.xml");
  HormoneController controller(r, thesis(thesisGaits()));
  std::vector<double> targets(7);
  for (long k = 0; k < 5; ++k) {  // legs get their parameters in step 5
    controller.communicate(k, ControlTick{}, RobotSensors{});
    controller.jointTargets(ControlTick{0, 0.05 + 0.1 * static_cast<double>(k), 0.002}, RobotSensors{}, targets);
    for (int leg : {4, 5, 6}) EXPECT_EQ(targets[static_cast<size_t>(leg)], 0.0) << "step " << k;
    controller.deliver(k);
  }
  controller.communicate(5, ControlTick{}, RobotSensors{});
  controller.jointTargets(ControlTick{0, 0.55, 0.002}, RobotSensors{}, targets);
  EXPECT_NE(targets[4], 0.0);
}

TEST(Protocol, UnrecognisedRobotHoldsStill) {
  const auto r = robot("kusanagi-2.xml");
  const auto outcome = runProtocolDry(r, thesis(nullptr));
  EXPECT_FALSE(outcome.configuration.has_value());
  EXPECT_FALSE(outcome.headModule.has_value());  // both modules are legs, as in the seed: no head
  for (const auto& m : outcome.modules) EXPECT_EQ(m.role, ModuleRole::Leg);
  HormoneController controller(r, thesis(thesisGaits()));
  MujocoSimulation sim(MujocoModel::build(r, {}));
  RunOptions options;
  options.duration = 2.0;
  const RunResult result = runController(sim, controller, options);
  EXPECT_LT(*result.distance, 1e-3);
  for (double a : sim.jointAngles()) EXPECT_NEAR(a, 0.0, 1.0);
  EXPECT_FALSE(controller.discoveryCompleteStep().has_value());
}

// The thesis protocol knows its three robots. On others its modules may not agree (several heads)
// or keep passing keys around; the dry run follows them until they settle and the keys are refused,
// instead of being taken from a passing state (regression: a 9-module tree was evolved for keys its
// modules did not end with, and then ran with two heads and a module without parameters).
TEST(Protocol, ThesisProtocolOnARobotItDoesNotKnowIsRefusedNotKeyedFromAPassingState) {
  const auto walker = robot("walker-6.xml");
  const auto w = runProtocolDry(walker, thesis(nullptr));
  EXPECT_EQ(w.heads, (std::vector<int>{0, 1, 2}));
  EXPECT_FALSE(w.configuration.has_value());
  EXPECT_EQ(errorOf([&] { protocolKeys(w, *walker); }),
            walker->sourceFile() +
                ": the thesis protocol does not recognise this robot (modules 0, 1 and 2 all act as the head; it "
                "knows the thesis' three robots): use --protocol tree");

  const auto tree = randomTree(9, 1, cad::defaultModule());
  const auto t = runProtocolDry(tree, thesis(nullptr));
  EXPECT_FALSE(t.settled);
  EXPECT_FALSE(t.discoverySteps.has_value());
  EXPECT_NE(errorOf([&] { protocolKeys(t, *tree); }).find("the thesis protocol does not settle on this robot"),
            std::string::npos);
  // The tree protocol settles on it, with one root.
  const auto treeOutcome = runProtocolDry(tree, {Protocol::tree(), nullptr});
  EXPECT_TRUE(treeOutcome.settled);
  EXPECT_EQ(treeOutcome.heads.size(), 1u);
  EXPECT_EQ(protocolKeys(treeOutcome, *tree).size(), 9u);

  // The thesis' robots settle with one head and the keys they had at once.
  for (const auto& expected : kRobots) {
    const auto outcome = runProtocolDry(robot(expected.file), thesis(nullptr));
    EXPECT_TRUE(outcome.settled) << expected.file;
    EXPECT_EQ(outcome.heads, std::vector<int>{expected.head}) << expected.file;
  }
}

TEST(Protocol, DiscoveryTimeScalesWithTheCommunicationPeriod) {
  // The time is the run's own: the clock of the first control step in which every module drives its
  // joint with its parameters. Six steps after the local IDs (known after the first exchange at
  // step 1), i.e. at communication step 7, whatever t_comm is.
  const auto r = robot("multidof-11-2.xml");
  for (double tComm : {0.05, 0.1, 0.2}) {
    HormoneController controller(r, thesis(thesisGaits()));
    MujocoSimulation sim(MujocoModel::build(r, {}));
    RunOptions options;
    options.duration = 2.0;
    options.communicationPeriod = tComm;
    runController(sim, controller, options);
    ASSERT_EQ(controller.discoverySteps(), 6) << "t_comm " << tComm;
    ASSERT_TRUE(controller.parametersCompleteTime().has_value()) << "t_comm " << tComm;
    EXPECT_NEAR(*controller.parametersCompleteTime(), 7 * tComm, 1e-9) << "t_comm " << tComm;
  }
}

TEST(Protocol, MissingKeyIsNamedBeforeRunning) {
  auto gaits = readGaitLibrary(kSource / "gaits/thesis", {}, nullptr);
  GaitTable withoutLeg;
  for (const auto& [key, params] : gaits.tables.at(1).rows())
    if (key != kLegBase + 3) withoutLeg.set(key, params);
  gaits.tables[1] = withoutLeg;
  try {
    checkGaitLibraryCovers(runProtocolDry(robot("multidof-7-tripod.xml"), thesis(nullptr)), gaits, "gaits/x");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("module 6 (leg) will look up key 83524, which T1.txt lacks"),
              std::string::npos)
        << e.what();
  }
  gaits.tables.erase(1);
  EXPECT_THROW(checkGaitLibraryCovers(runProtocolDry(robot("multidof-7-tripod.xml"), thesis(nullptr)), gaits, "g"),
               Error);
}

TEST(KeyedGait, GenotypeRowsGoToTheProtocolsKeys) {
  const auto r = robot("multidof-7-tripod.xml");
  Genotype g;
  for (int i = 0; i < 7; ++i) g.modules.push_back({static_cast<double>(i), 0, 0});
  g.frequency = 0.8;
  const KeyedGait keyed = keyGenotype(r, g, Protocol::thesis());
  EXPECT_EQ(keyed.configuration, 1);
  EXPECT_EQ(keyed.frequency, 0.8);
  EXPECT_EQ(keyed.table.find(kLegBase + 2)->amplitude, 4.0);  // module 4 hangs from the head's back
  EXPECT_EQ(keyed.table.find(31466)->amplitude, 0.0);
  EXPECT_THROW(keyGenotype(robot("kusanagi-2.xml"), Genotype{{{1, 0, 0}, {1, 0, 0}}, 1.0}, Protocol::thesis()), Error);
}

TEST(KeyedGait, MultiDof11LegsAreKeyedAsTheSeedsVectorToTable) {
  Genotype g;
  for (int i = 0; i < 11; ++i) g.modules.push_back({static_cast<double>(i), 0, 0});
  g.frequency = 0.8;
  const KeyedGait keyed = keyGenotype(robot("multidof-11-2.xml"), g, Protocol::thesis());
  EXPECT_EQ(keyed.table.find(83523)->amplitude, 7.0);
  EXPECT_EQ(keyed.table.find(83524)->amplitude, 8.0);
  EXPECT_EQ(keyed.table.find(83521)->amplitude, 9.0);
  EXPECT_EQ(keyed.table.find(83522)->amplitude, 10.0);
}

// The seed's gait folder as it shipped (docs/spec.md §4), under its own folder name with a space.
TEST(GaitLibrary, ReadsTheSeedsFolderAsItIs) {
  Diagnostics notes;
  const auto gaits = readGaitLibrary(kSource / "tests/data/seed/data/gait tables", {}, &notes);
  EXPECT_EQ(gaits.tables.size(), 3u);
  EXPECT_EQ(gaits.tables.at(0).find(83523)->amplitude, 43.5659);
  EXPECT_EQ(gaits.tables.at(1).find(31466)->amplitude, 15.0855);
  EXPECT_EQ(gaits.tables.at(2).find(80050)->amplitude, 21.7126);
  EXPECT_EQ(gaits.frequencies.find(0), 0.841015);
  EXPECT_EQ(gaits.frequencies.find(1), 1.26509);
  EXPECT_EQ(gaits.frequencies.find(2), 1.30367);
  EXPECT_EQ(gaits.tableSources.at(1).filename(), "multidof-7-tripod-gaittable.txt");
  for (const char* file : {"multidof-7-tripod.xml", "multidof-9-quad.xml", "multidof-11-2.xml"})
    EXPECT_NO_THROW(checkGaitLibraryCovers(runProtocolDry(robot(file), thesis(nullptr)), gaits, "seed")) << file;
}

TEST(GaitLibrary, TableFileNames) {
  EXPECT_EQ(configurationOfTableFile("T1.txt"), 1);
  EXPECT_EQ(configurationOfTableFile("T12.txt"), 12);
  EXPECT_EQ(configurationOfTableFile("multidof-11-2-gaittable.txt"), 0);
  EXPECT_EQ(configurationOfTableFile("multidof-9-quad-gaittable.txt"), 2);
  EXPECT_EQ(configurationOfTableFile("Todo.txt"), std::nullopt);
  EXPECT_EQ(configurationOfTableFile("T1.txt.bak"), std::nullopt);
  EXPECT_EQ(configurationOfTableFile("frequencies.txt"), std::nullopt);
}

}  // namespace
}  // namespace hormodular
