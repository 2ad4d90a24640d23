// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "test_names.hpp"

#include <filesystem>
#include <set>

#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/keyed_gait.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormodular/sim/mujoco_backend.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

RobotPtr robot(const std::string& file) { return loadRobotFile(kSource / "robots" / file).robot; }

std::shared_ptr<const GaitLibrary> thesisGaits() {
  return std::make_shared<GaitLibrary>(readGaitLibrary(kSource / "gaits/thesis", std::nullopt, nullptr));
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
// (tripod, quad) or the shoulder's (0/1 right/left of 31466, 2/3 of 70056) in MultiDof-11-2.
constexpr std::uint32_t kLegBase = 83521;
const Expected kRobots[] = {
    {"multidof-7-tripod.xml", 1, 0, 4, {31466, 80628, 80339, 80917, kLegBase + 2, kLegBase + 1, kLegBase + 3}},
    {"multidof-9-quad.xml", 2, 0, 4,
     {31464, 80628, 80339, 80917, kLegBase + 2, kLegBase + 1, kLegBase + 3, 80050, kLegBase + 0}},
    {"multidof-11-2.xml", 0, 1, 6,
     {31466, 80628, 80339, 80917, 70056, 82651, 83229, kLegBase + 0, kLegBase + 1, kLegBase + 2, kLegBase + 3}},
};

class EachRobot : public ::testing::TestWithParam<Expected> {};

TEST_P(EachRobot, EveryModuleEndsWithTheRightKeyAndDiscoveryTakesTheThesisSteps) {
  const Expected& e = GetParam();
  const auto r = robot(e.file);
  HormoneController controller(r, thesisGaits());
  for (long k = 0; k < 12; ++k) {
    controller.communicate(k);
    controller.deliver(k);
  }
  ASSERT_EQ(controller.modules().size(), e.keys.size());
  for (size_t i = 0; i < e.keys.size(); ++i) {
    const auto& m = controller.modules()[i];
    EXPECT_EQ(m.key(), e.keys[i]) << "module " << i;
    EXPECT_EQ(m.configurationId(), e.configuration) << "module " << i;
    EXPECT_EQ(m.isHead(), static_cast<int>(i) == e.head) << "module " << i;
    EXPECT_EQ(m.localId()->value(), r->module(static_cast<int>(i)).localId.value());
  }
  EXPECT_EQ(controller.localIdsKnownStep(), 1);
  EXPECT_EQ(controller.discoverySteps(), e.discoverySteps);
  EXPECT_EQ(controller.discoveryCompleteStep(), 1 + e.discoverySteps);
}

TEST_P(EachRobot, HormonesTravelOnlyBetweenBoltedConnectors) {
  const auto r = robot(GetParam().file);
  HormoneController controller(r, nullptr);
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
    controller.communicate(k);
    controller.deliver(k);
  }
  EXPECT_EQ(types, (std::set<std::string>{"ping", "leg", "head"}));
  EXPECT_GT(delivered, 0);
}

INSTANTIATE_TEST_SUITE_P(Thesis, EachRobot, ::testing::ValuesIn(kRobots),
                         [](const auto& info) { return hormodular::testing::testName(info.param.file); });

TEST(Protocol, DryRunGivesTheSameKeysAsTheController) {
  const auto outcome = runProtocolDry(robot("multidof-11-2.xml"));
  EXPECT_EQ(outcome.configurationId, protocol::kMultiDof11);
  EXPECT_EQ(outcome.headModule, 1);
  EXPECT_EQ(outcome.modules[9].key, kLegBase + 2);
  EXPECT_EQ(outcome.modules[4].role, ModuleRole::Shoulder);
  EXPECT_EQ(outcome.modules[2].role, ModuleRole::Limb);
  EXPECT_EQ(outcome.modules[9].role, ModuleRole::Leg);
}

TEST(Protocol, ModulesHoldStillUntilTheyHaveParameters) {
  const auto r = robot("multidof-7-tripod.xml");
  HormoneController controller(r, thesisGaits());
  std::vector<double> targets(7);
  for (long k = 0; k < 5; ++k) {  // legs get their parameters in step 5
    controller.communicate(k);
    controller.jointTargets(0.05 + 0.1 * static_cast<double>(k), targets);
    for (int leg : {4, 5, 6}) EXPECT_EQ(targets[static_cast<size_t>(leg)], 0.0) << "step " << k;
    controller.deliver(k);
  }
  controller.communicate(5);
  controller.jointTargets(0.55, targets);
  EXPECT_NE(targets[4], 0.0);
}

TEST(Protocol, UnrecognisedRobotHoldsStill) {
  const auto r = robot("kusanagi-2.xml");
  const auto outcome = runProtocolDry(r);
  EXPECT_FALSE(outcome.configurationId.has_value());
  EXPECT_EQ(outcome.unrecognisedLegCount, 1);
  HormoneController controller(r, thesisGaits());
  MujocoSimulation sim(MujocoModel::build(r, {}));
  RunOptions options;
  options.duration = 2.0;
  options.controlPeriod = SimulationSettings{}.timestep;
  const RunResult result = runController(sim, controller, options);
  EXPECT_LT(*result.distance, 1e-3);
  for (double a : sim.jointAngles()) EXPECT_NEAR(a, 0.0, 1.0);
  EXPECT_FALSE(controller.discoveryCompleteStep().has_value());
}

TEST(Protocol, DiscoveryTimeScalesWithTheCommunicationPeriod) {
  const auto r = robot("multidof-11-2.xml");
  std::vector<double> completeSeconds;
  for (double tComm : {0.05, 0.1, 0.2}) {
    HormoneController controller(r, thesisGaits());
    MujocoSimulation sim(MujocoModel::build(r, {}));
    RunOptions options;
    options.duration = 2.0;
    options.controlPeriod = SimulationSettings{}.timestep;
    options.communicationPeriod = tComm;
    runController(sim, controller, options);
    ASSERT_EQ(controller.discoverySteps(), 6);
    completeSeconds.push_back(static_cast<double>(*controller.discoveryCompleteStep()) * tComm);
  }
  EXPECT_NEAR(completeSeconds[1], 2 * completeSeconds[0], 1e-12);
  EXPECT_NEAR(completeSeconds[2], 2 * completeSeconds[1], 1e-12);
  EXPECT_NEAR(completeSeconds[1], 0.7, 1e-12);
}

TEST(Protocol, MissingKeyIsNamedBeforeRunning) {
  auto gaits = readGaitLibrary(kSource / "gaits/thesis", std::nullopt, nullptr);
  GaitTable withoutLeg;
  for (const auto& [key, params] : gaits.tables.at(1).rows())
    if (key != kLegBase + 3) withoutLeg.set(key, params);
  gaits.tables[1] = withoutLeg;
  try {
    checkGaitLibraryCovers(runProtocolDry(robot("multidof-7-tripod.xml")), gaits, "gaits/x");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("module 6 (leg) will look up key 83524, which T1.txt lacks"), std::string::npos)
        << e.what();
  }
  gaits.tables.erase(1);
  EXPECT_THROW(checkGaitLibraryCovers(runProtocolDry(robot("multidof-7-tripod.xml")), gaits, "g"), Error);
}

TEST(KeyedGait, GenotypeRowsGoToTheProtocolsKeys) {
  const auto r = robot("multidof-7-tripod.xml");
  Genotype g;
  for (int i = 0; i < 7; ++i) g.modules.push_back({static_cast<double>(i), 0, 0});
  g.frequency = 0.8;
  const KeyedGait keyed = keyGenotype(r, g);
  EXPECT_EQ(keyed.configurationId, 1);
  EXPECT_EQ(keyed.frequency, 0.8);
  EXPECT_EQ(keyed.table.find(kLegBase + 2)->amplitude, 4.0);  // module 4 hangs from the head's back
  EXPECT_EQ(keyed.table.find(31466)->amplitude, 0.0);
  EXPECT_THROW(keyGenotype(robot("kusanagi-2.xml"), Genotype{{{1, 0, 0}, {1, 0, 0}}, 1.0}), Error);
}

}  // namespace
}  // namespace hormodular
