// SPDX-License-Identifier: GPL-3.0-or-later
// The module firmware's C (firmware/module/) against the C++ tree protocol, and its link frames.
#include "hormodular/hormones/firmware_program.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "frame.h"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "hormones/hormone_frames.hpp"
#include "hormones/random_rule_testing.hpp"
#include "hormones/tree_program.hpp"
#include "module.h"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

std::shared_ptr<const GaitLibrary> shippedTreeGaits() {
  static const auto gaits = std::make_shared<const GaitLibrary>(readGaitLibrary(kSource / "gaits/tree", {}, nullptr));
  return gaits;
}

ModuleProgramSetup setupFor(bool firmware, std::shared_ptr<const GaitLibrary> gaits = nullptr,
                            GaitModelPtr model = defaultGaitModel()) {
  ModuleProgramSetup setup{Protocol::tree(), std::move(gaits)};
  setup.gaitModel = std::move(model);
  if (firmware) setup.program = firmwareModuleProgram();
  return setup;
}

// Everything the protocol decides must be equal; the parameters are the tables' numbers as floats.
void expectSameOutcome(const ProtocolOutcome& cpp, const ProtocolOutcome& firmware, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(cpp.configuration, firmware.configuration);
  EXPECT_EQ(cpp.discoverySteps, firmware.discoverySteps);
  EXPECT_EQ(cpp.heads, firmware.heads);
  EXPECT_EQ(cpp.keySteps, firmware.keySteps);
  EXPECT_EQ(cpp.firstCompleteStep, firmware.firstCompleteStep);
  EXPECT_EQ(cpp.settled, firmware.settled);
  ASSERT_EQ(cpp.modules.size(), firmware.modules.size());
  for (size_t i = 0; i < cpp.modules.size(); ++i) {
    SCOPED_TRACE("module " + std::to_string(i));
    const ModuleStatus& a = cpp.modules[i];
    const ModuleStatus& b = firmware.modules[i];
    EXPECT_EQ(a.localId, b.localId);
    EXPECT_EQ(a.role, b.role);
    EXPECT_EQ(a.configuration, b.configuration);
    EXPECT_EQ(a.key, b.key);
    EXPECT_EQ(a.discoveredStep, b.discoveredStep);
    EXPECT_EQ(a.isHead, b.isHead);
    EXPECT_EQ(a.gait, b.gait);
    ASSERT_EQ(a.parameters.has_value(), b.parameters.has_value());
    if (a.parameters) {
      EXPECT_NEAR(a.parameters->amplitude, b.parameters->amplitude, 1e-4);
      EXPECT_NEAR(a.parameters->offset, b.parameters->offset, 1e-4);
      EXPECT_NEAR(a.parameters->phase, b.parameters->phase, 1e-3);
    }
  }
}

TEST(FirmwareProgram, ShippedRobotsGetTheCppProtocolsKeysAndSteps) {
  int robots = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kSource / "robots")) {
    const RobotPtr robot = loadRobotFile(entry.path()).robot;
    for (bool withGaits : {false, true}) {
      const auto gaits = withGaits ? shippedTreeGaits() : nullptr;
      const auto cpp = runProtocolDry(robot, setupFor(false, gaits));
      const auto firmware = runProtocolDry(robot, setupFor(true, gaits));
      ASSERT_TRUE(cpp.configuration) << entry.path();
      expectSameOutcome(cpp, firmware, entry.path().filename().string() + (withGaits ? " with gaits" : ""));
    }
    ++robots;
  }
  EXPECT_GE(robots, 6);
}

TEST(FirmwareProgram, RandomTreesUpToThirtyModulesGetTheSameKeys) {
  for (int modules = 1; modules <= 30; ++modules)
    for (std::uint64_t seed : {1, 2, 3}) {
      const RobotPtr robot =
          randomTree(modules, seed * 1000 + static_cast<std::uint64_t>(modules), cad::defaultModule());
      expectSameOutcome(runProtocolDry(robot, setupFor(false)), runProtocolDry(robot, setupFor(true)),
                        std::to_string(modules) + " modules, seed " + std::to_string(seed));
    }
}

TEST(FirmwareProgram, TheConcurrentTransportDrawsTheSameLossesAndGivesTheSameSteps) {
  TransportSettings transport;
  transport.loss = 0.2;
  transport.duplicate = 0.1;
  transport.latencyMs = 20;
  transport.driftPpm = 5000;
  transport.randomPhase = true;
  transport.seed = 7;
  const RobotPtr robot = loadRobotFile(kSource / "robots/multidof-11-2.xml").robot;
  const auto cpp = runProtocolDry(robot, setupFor(false), transport);
  const auto firmware = runProtocolDry(robot, setupFor(true), transport);
  ASSERT_TRUE(cpp.firstCompleteStep);
  expectSameOutcome(cpp, firmware, "multidof-11-2, 20 % loss");
}

TEST(FirmwareProgram, ADefaultGaitAndCouplingRunAsInCpp) {
  // walker-6's signature is in the shipped folder; a random tree's is not: the default gait.
  const RobotPtr robot = randomTree(9, 4, cad::defaultModule());
  const auto gaits = shippedTreeGaits();
  const auto& models = gaitModels();
  const auto cpp = runProtocolDry(robot, setupFor(false, gaits, models.get("cpg")));
  const auto firmware = runProtocolDry(robot, setupFor(true, gaits, models.get("cpg")));
  ASSERT_EQ(cpp.modules.front().gait, GaitOrigin::Default);
  expectSameOutcome(cpp, firmware, "random tree, default gait, cpg");
  EXPECT_EQ(firmware.modules.front().parameters->extra, std::vector<double>{10.0});  // kDefaultCoupling
}

TEST(FirmwareProgram, RefusesAGaitModelItDoesNotRun) {
  const auto& models = gaitModels();
  auto setup = setupFor(true, shippedTreeGaits(), models.get("cpg-feedback"));
  EXPECT_THROW(makeModuleProgram(setup), Error);
  EXPECT_TRUE(firmwareRunsGaitModel("cpg"));
  EXPECT_TRUE(firmwareRunsGaitModel("rule:my-rule.txt"));
  EXPECT_FALSE(firmwareRunsGaitModel("cpg-feedback"));
}

// ---- the module rule in the firmware ----

hm_rule_place firmwarePlace(const RulePlace& p) {
  hm_rule_place f{};
  f.root = p.root ? 1 : 0;
  f.children = static_cast<std::uint8_t>(p.children);
  f.subtree_height = static_cast<std::uint16_t>(p.subtreeHeight);
  f.rest_height = static_cast<std::uint16_t>(p.restHeight);
  f.parent_connector = static_cast<std::uint8_t>(p.parentConnector ? code(*p.parentConnector) : HM_NO_CONNECTOR);
  f.own_connector = static_cast<std::uint8_t>(p.ownConnector ? code(*p.ownConnector) : HM_NO_CONNECTOR);
  f.rotation = static_cast<std::uint8_t>(p.rotation);
  const Orientation& o = p.orientation;
  f.orientation = {quarterTurnCode(o.roll), quarterTurnCode(o.pitch), quarterTurnCode(o.yaw)};
  return f;
}

// Places of every kind: the root and children, every orientation, connector pair and rotation,
// 0..4 children, heights up to 12.
std::vector<RulePlace> everyKindOfPlace() {
  std::vector<RulePlace> places;
  const int angles[] = {0, 90, 180, -90};
  int n = 0;
  for (int roll : angles)
    for (int pitch : angles)
      for (int yaw : angles) {
        RulePlace root;
        root.root = true;
        root.children = n % 5;
        root.subtreeHeight = root.children == 0 ? 0 : 1 + n % 12;
        root.orientation = Orientation{roll, pitch, yaw};
        places.push_back(root);
        for (int parent = 0; parent < 4; ++parent)
          for (int own = 0; own < 4; ++own, ++n) {
            RulePlace p;
            p.children = n % 4;
            p.subtreeHeight = p.children == 0 ? 0 : 1 + n % 12;
            p.restHeight = 1 + n % 9;
            p.parentConnector = connectorFromCode(parent);
            p.ownConnector = connectorFromCode(own);
            p.rotation = n % 4;
            p.orientation = Orientation{roll, pitch, yaw};
            places.push_back(p);
          }
      }
  return places;
}

struct FloatRule {
  std::vector<float> parameters;
  hm_rule rule{};
  explicit FloatRule(const ModuleRule& r) {
    for (double p : r.parameters()) parameters.push_back(static_cast<float>(p));
    rule.hidden = static_cast<std::uint8_t>(r.hidden());
    rule.parameters = parameters.data();
  }
};

TEST(FirmwareRule, InputsAreTheCppRuleInputsAtEveryKindOfPlace) {
  const auto places = everyKindOfPlace();
  ASSERT_EQ(places.size(), 64u * 17u);
  for (const RulePlace& place : places) {
    const RuleInputs cpp = ruleInputs(place);
    const hm_rule_place f = firmwarePlace(place);
    float firmware[HM_RULE_INPUTS];
    hm_rule_inputs(&f, firmware);
    for (int i = 0; i < kRuleInputCount; ++i)
      ASSERT_NEAR(firmware[i], cpp[static_cast<size_t>(i)], 1e-6) << ruleInputNames()[static_cast<size_t>(i)];
  }
}

// The network in float against the C++ one in double: outputs within 1e-3 degrees (float's 24 bits
// over sums of up to 51 terms), on linear rules and rules of 1, 8 and 32 hidden units.
TEST(FirmwareRule, OutputsAreTheCppRulesInFloat) {
  std::vector<ModuleRule> rules{*shippedRule(), travellingWaveRule()};
  for (int hidden : {0, 1, 8, 32})
    for (std::uint64_t seed : {1, 2}) rules.push_back(testing::randomRule(hidden, seed * 100 + hidden, 1.5));
  const auto places = everyKindOfPlace();
  for (const ModuleRule& rule : rules) {
    SCOPED_TRACE(std::to_string(rule.hidden()) + " hidden units");
    const FloatRule f(rule);
    EXPECT_NEAR(hm_rule_frequency(&f.rule), rule.frequencyHz(), 1e-6);
    double largest = 0;
    for (const RulePlace& place : places) {
      const RuleOutputs cpp = rule.evaluate(place);
      const hm_rule_place p = firmwarePlace(place);
      float inputs[HM_RULE_INPUTS];
      hm_rule_inputs(&p, inputs);
      const hm_rule_outputs firmware = hm_rule_evaluate(&f.rule, inputs);
      ASSERT_NEAR(firmware.amplitude_deg, cpp.amplitudeDeg, 1e-3);
      ASSERT_NEAR(firmware.offset_deg, cpp.offsetDeg, 1e-3);
      ASSERT_NEAR(firmware.lag_deg, cpp.lagDeg, 1e-3);
      ASSERT_NEAR(firmware.coupling, cpp.coupling, 1e-4);
      largest = std::max(largest, std::abs(firmware.lag_deg - cpp.lagDeg));
    }
    ::testing::Test::RecordProperty("largest_lag_difference_deg", std::to_string(largest));
  }
}

// The firmware's joint targets against the C++ program's, control step by control step in lock
// step (5 ms control steps, a communication step every 100 ms), within 0.1°: the rule in float with
// the phase carried as 1/65536 turns (0.0055°) from module to module. The statuses agree on where
// every module's gait came from.
void expectCppJointTargets(const RobotPtr& robot, ModuleProgramSetup setup, GaitOrigin expected, double seconds,
                           const std::string& what) {
  SCOPED_TRACE(what);
  constexpr double kDt = 0.005;
  constexpr long kStepsPerCommunication = 20;
  HormoneController cpp(robot, setup);
  setup.program = firmwareModuleProgram();
  HormoneController firmware(robot, setup);
  const auto n = static_cast<size_t>(robot->moduleCount());
  std::vector<double> cppTargets(n), firmwareTargets(n), low(n, 1e9), high(n, -1e9);
  double largest = 0;
  const long steps = std::lround(seconds / kDt);
  for (long k = 0; k < steps; ++k) {
    const ControlTick tick{k, static_cast<double>(k) * kDt, kDt};
    const bool communication = k % kStepsPerCommunication == 0;
    if (communication) {
      cpp.communicate(k / kStepsPerCommunication, tick, RobotSensors{});
      firmware.communicate(k / kStepsPerCommunication, tick, RobotSensors{});
    }
    cpp.jointTargets(tick, RobotSensors{}, cppTargets);
    firmware.jointTargets(tick, RobotSensors{}, firmwareTargets);
    if (communication) {
      cpp.deliver(k / kStepsPerCommunication);
      firmware.deliver(k / kStepsPerCommunication);
    }
    for (size_t i = 0; i < n; ++i) {
      ASSERT_NEAR(firmwareTargets[i], cppTargets[i], 0.1) << "module " << i << " at " << tick.time << " s";
      largest = std::max(largest, std::abs(firmwareTargets[i] - cppTargets[i]));
      low[i] = std::min(low[i], cppTargets[i]);
      high[i] = std::max(high[i], cppTargets[i]);
    }
  }
  for (size_t i = 0; i < n; ++i) {
    SCOPED_TRACE("module " + std::to_string(i));
    const ModuleStatus a = cpp.status(i), b = firmware.status(i);
    EXPECT_EQ(a.gait, expected);
    EXPECT_EQ(b.gait, a.gait);
    EXPECT_EQ(b.key, a.key);
    ASSERT_TRUE(a.parameters && b.parameters);
    EXPECT_NEAR(b.parameters->amplitude, a.parameters->amplitude, 1e-3);
    EXPECT_NEAR(b.parameters->offset, a.parameters->offset, 1e-3);
    EXPECT_NEAR(b.parameters->phase, a.parameters->phase, 0.05);
    ASSERT_EQ(b.parameters->extra.size(), a.parameters->extra.size());
    for (size_t e = 0; e < a.parameters->extra.size(); ++e)
      EXPECT_NEAR(b.parameters->extra[e], a.parameters->extra[e], 1e-4);
    if (a.parameters->amplitude > 1) {
      EXPECT_GT(high[i] - low[i], 1.0);  // it runs its gait
    }
  }
  ::testing::Test::RecordProperty("largest_difference_deg", std::to_string(largest));
}

std::vector<std::pair<std::string, RobotPtr>> shippedRobotsAndRandomTrees() {
  std::vector<std::pair<std::string, RobotPtr>> robots;
  for (const auto& entry : std::filesystem::directory_iterator(kSource / "robots"))
    if (entry.path().extension() == ".xml")
      robots.push_back({entry.path().filename(), loadRobotFile(entry.path()).robot});
  std::sort(robots.begin(), robots.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  robots.push_back({"random tree of 9", randomTree(9, 4, cad::defaultModule())});
  robots.push_back({"random tree of 16", randomTree(16, 37, cad::defaultModule())});
  return robots;
}

std::shared_ptr<const GaitLibrary> noTables() {
  auto library = std::make_shared<GaitLibrary>();
  library->protocol = Protocol::tree();
  return library;
}

TEST(FirmwareProgram, TheShippedDefaultRuleGivesTheCppJointTargets) {
  const auto& models = gaitModels();
  for (const auto& [name, robot] : shippedRobotsAndRandomTrees()) {
    expectCppJointTargets(robot, setupFor(false, noTables()), GaitOrigin::Default, 3.0, name + ", sinusoid");
    expectCppJointTargets(robot, setupFor(false, noTables(), models.get("cpg")), GaitOrigin::Default, 3.0,
                          name + ", cpg");
  }
}

TEST(FirmwareProgram, ADefaultRuleWithHiddenUnitsGivesTheCppJointTargets) {
  const auto& models = gaitModels();
  for (const auto& [name, robot] : shippedRobotsAndRandomTrees()) {
    auto setup = setupFor(false, noTables(), models.get("cpg"));
    setup.defaultRule = std::make_shared<const ModuleRule>(testing::randomRule(8, 11));
    expectCppJointTargets(robot, setup, GaitOrigin::Default, 3.0, name);
  }
}

// `--gait-model rule:FILE`: every module runs the rule on the cpg oscillator, tables or not.
TEST(FirmwareProgram, ARuleEverywhereGivesTheCppJointTargets) {
  for (const auto& [name, robot] : shippedRobotsAndRandomTrees())
    for (int hidden : {0, 8}) {
      const auto model = std::make_shared<const RuleGaitModel>(
          std::make_shared<const ModuleRule>(testing::randomRule(hidden, 23 + static_cast<std::uint64_t>(hidden))),
          "random.txt");
      expectCppJointTargets(robot, setupFor(false, shippedTreeGaits(), model), GaitOrigin::Rule, 3.0,
                            name + ", " + std::to_string(hidden) + " hidden units");
    }
}

// --no-default-gait: a configuration without a table holds still, under any default rule.
TEST(FirmwareProgram, WithoutTheDefaultGaitAShapeWithoutATableHoldsStill) {
  const RobotPtr robot = randomTree(9, 4, cad::defaultModule());
  auto setup = setupFor(true, noTables());
  setup.defaultGait = false;
  const auto outcome = runProtocolDry(robot, setup);
  for (const ModuleStatus& m : outcome.modules) {
    EXPECT_EQ(m.gait, GaitOrigin::None);
    EXPECT_FALSE(m.parameters);
  }
}

TEST(HormoneFrames, EveryTreeHormoneGoesThroughAFrameUnchanged) {
  const std::vector<Hormone> hormones = {
      {Connector::Left, PingHormone{Orientation{90, 180, -90}}},
      {Connector::Right, SubtreeHormone{0xfedcba9876543210ULL, 513}},
      {Connector::Back, TreeHeadHormone{0x0123456789abcdefULL, (1ULL << 48) - 3, 40000}},
      {Connector::Front, PhaseHormone{65535}},
  };
  for (const Hormone& h : hormones) {
    const auto bytes = encodeHormoneFrame(h);
    ASSERT_EQ(bytes.size(), HM_FRAME_OVERHEAD + payloadBytes(h)) << typeName(h);
    hm_frame_reader reader{};
    int done = 0;
    for (std::uint8_t b : bytes) done += hm_frame_reader_put(&reader, b, 1.5f) == HM_FRAME_DONE;
    ASSERT_EQ(done, 1);
    const auto back = decodeHormoneFrame(reader.frame);
    ASSERT_TRUE(back);
    EXPECT_EQ(back->source, h.source);
    if (const auto* ping = std::get_if<PingHormone>(&h.payload))
      EXPECT_EQ(std::get<PingHormone>(back->payload).senderOrientation.rotation(), ping->senderOrientation.rotation());
    else
      EXPECT_EQ(*back, h) << typeName(h);
    EXPECT_FLOAT_EQ(static_cast<float>(back->arrivedAt), 1.5f);
  }
  EXPECT_TRUE(encodeHormoneFrame({Connector::Front, LegHormone{}}).empty());
}

// A module that has heard a corrupted, a truncated or a garbage frame drops and counts it, and acts
// on nothing it said.
TEST(HormoneFrames, ABadFrameIsDroppedCountedAndNeverActedOn) {
  const auto ping = encodeHormoneFrame({Connector::Back, PingHormone{}});
  auto feed = [](hm_module& m, const std::vector<std::uint8_t>& bytes) {
    for (std::uint8_t b : bytes) hm_module_receive(&m, 0, b, 0.1f);
  };
  auto linked = [](const hm_module& m) {
    hm_module copy = m;
    hm_module_communicate(&copy, 1, 0.1f);
    return copy.ports[0].linked != 0;
  };
  for (size_t corrupt = 1; corrupt < ping.size(); ++corrupt) {  // every byte after the sync
    hm_module m;
    hm_module_init(&m, nullptr, nullptr, HM_MODEL_SINUSOID, 1, 0);
    auto bad = ping;
    bad[corrupt] ^= 0x10;
    feed(m, bad);
    EXPECT_FALSE(linked(m)) << "byte " << corrupt;
    hm_module_link_quiet(&m, 0);
    EXPECT_EQ(m.frames_dropped + m.frames_ignored, 1u) << "byte " << corrupt;
  }
  hm_module m;
  hm_module_init(&m, nullptr, nullptr, HM_MODEL_SINUSOID, 1, 0);
  feed(m, {ping.begin(), ping.end() - 2});  // cut off
  hm_module_link_quiet(&m, 0);
  EXPECT_EQ(m.frames_dropped, 1u);
  feed(m, {0x00, 0xff, 0x13, 0x37});  // garbage without a sync byte: nothing begins
  hm_module_link_quiet(&m, 0);
  EXPECT_EQ(m.frames_dropped, 1u);
  feed(m, {HM_FRAME_SYNC, HM_FRAME_PING, 0, 200});  // a length no frame has
  EXPECT_EQ(m.frames_dropped, 2u);
  EXPECT_FALSE(linked(m));
  feed(m, ping);  // after all that, a good frame still gets through
  EXPECT_TRUE(linked(m));
  EXPECT_EQ(m.frames_dropped, 2u);
}

TEST(HormoneFrames, AnInboxThatOverflowsCountsWhatItCouldNotHold) {
  hm_module m;
  hm_module_init(&m, nullptr, nullptr, HM_MODEL_SINUSOID, 1, 0);
  const auto ping = encodeHormoneFrame({Connector::Back, PingHormone{}});
  for (int i = 0; i < HM_INBOX_FRAMES + 3; ++i)
    for (std::uint8_t b : ping) hm_module_receive(&m, 2, b, 0);
  EXPECT_EQ(m.ports[2].inbox_count, HM_INBOX_FRAMES);
  EXPECT_EQ(m.frames_overflow, 3u);
}

TEST(FirmwareKeys, AreTheCppProtocolsKeys) {
  EXPECT_EQ(hm_root_key(), tree_protocol::rootKey());
  for (int parent = 0; parent < 4; ++parent)
    for (int own = 0; own < 4; ++own)
      for (int rotation = 0; rotation < 4; ++rotation)
        EXPECT_EQ(hm_child_key(123456789, static_cast<std::uint8_t>(parent), static_cast<std::uint8_t>(own),
                               static_cast<std::uint8_t>(rotation)),
                  tree_protocol::childKey(123456789, *connectorFromCode(parent), *connectorFromCode(own), rotation));
}

TEST(FirmwareKeys, RelativeRotationsAreTheCppOnes) {
  const int angles[] = {0, 90, 180, -90};
  int checked = 0;
  for (int local = 0; local < 4; ++local)
    for (int a : angles)
      for (int b : angles)
        for (int c : angles) {
          const Orientation own{a, b, 0};
          const Orientation remote{c, a, b};
          const auto expected = relativeRotation(*connectorFromCode(local), own, remote);
          const auto got = hm_relative_rotation(
              static_cast<std::uint8_t>(local),
              {quarterTurnCode(own.roll), quarterTurnCode(own.pitch), quarterTurnCode(own.yaw)},
              {quarterTurnCode(remote.roll), quarterTurnCode(remote.pitch), quarterTurnCode(remote.yaw)});
          EXPECT_EQ(expected.value_or(-1), got);
          checked += expected.has_value();
        }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace hormodular
