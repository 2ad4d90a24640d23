// SPDX-License-Identifier: GPL-3.0-or-later
// One emulated ATmega2560 per module, running the module firmware over UART links: the keys and
// discovery steps of the C++ tree protocol, its gait's joint targets, and its failures reported.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/module_emulation.hpp"
#include "cli/cli_runner.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "hormones/random_rule_testing.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;
const std::filesystem::path kElf = HORMODULAR_MODULE_ELF;  // built with gaits/tree

std::shared_ptr<const GaitLibrary> shippedTreeGaits() {
  static const auto gaits = std::make_shared<const GaitLibrary>(readGaitLibrary(kSource / "gaits/tree", {}, nullptr));
  return gaits;
}

// Every module's key, signature and discovery step against the C++ program's lock-step dry run.
// The firmware's step counter starts one step later than the dry run's (its first pings go out in
// its step 0, heard in step 1 as in the dry run), so the steps are equal.
void expectCppOutcome(const RobotPtr& robot, double seconds, const std::string& what) {
  SCOPED_TRACE(what);
  const auto cpp = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr});
  EmulatedModules emulated(app::emulatedModulesSetup(*robot, kElf, 0, 1, true));
  emulated.advanceTo(seconds);
  for (int i = 0; i < robot->moduleCount(); ++i) {
    const auto s = emulated.status(i);
    const auto& c = cpp.modules.at(static_cast<size_t>(i));
    EXPECT_EQ(s.key, c.key) << "module " << i;
    EXPECT_EQ(s.signature, c.configuration) << "module " << i;
    EXPECT_EQ(s.localId, c.localId->value()) << "module " << i;
    EXPECT_EQ(s.root, c.isHead) << "module " << i;
    EXPECT_EQ(s.framesDropped + s.framesOverflow + s.framesIgnored, 0u) << "module " << i;
    EXPECT_GT(s.busiestCommunicationCycles, 0u);
    EXPECT_LT(s.busiestCommunicationCycles, 1'600'000u);  // well inside its 100 ms (1.6 M cycles)
  }
  EXPECT_GT(emulated.bytesSent(), 0u);
}

TEST(EmulatedModules, TheTripodsSevenMcusFindTheCppKeys) {
  const RobotPtr tripod = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  expectCppOutcome(tripod, 1.5, "tripod");
}

TEST(EmulatedModules, RandomTreesUpToTwelveModulesFindTheCppKeys) {
  for (int modules : {2, 5, 9, 12}) {
    const RobotPtr robot = randomTree(modules, 77 + static_cast<std::uint64_t>(modules), cad::defaultModule());
    expectCppOutcome(robot, 0.1 * (2 * modules + 6), std::to_string(modules) + " modules");
  }
}

// Every shipped robot on emulated MCUs, one ctest each: run as `discover --emulate-modules` runs
// them (until every module has held its key for five communication steps), every module's key,
// signature, local ID, role, root, discovery step and gait origin are those of the C++ hormone
// controller with the same gait tables (the firmware's ELF is built with gaits/tree).
class EmulatedShippedRobot : public ::testing::TestWithParam<std::string> {};

TEST_P(EmulatedShippedRobot, EveryModuleFindsTheCppKeyLocalIdAndRole) {
  const RobotPtr robot = loadRobotFile(kSource / "robots" / (GetParam() + ".xml")).robot;
  const auto cpp = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), shippedTreeGaits()});
  ASSERT_TRUE(cpp.settled);
  app::EmulatedModulesController emulated(robot, app::emulatedModulesSetup(*robot, kElf, 0, 1, true));
  std::vector<double> targets(static_cast<size_t>(robot->moduleCount()));
  std::vector<ModuleStatus> found;
  int stable = 0;
  long step = 1;
  for (; step <= dryRunStepLimit(*robot) && stable < 5; ++step) {
    emulated.jointTargets(ControlTick{step, static_cast<double>(step + 1) * EmulatedModules::kCommunicationPeriod,
                                      EmulatedModules::kCommunicationPeriod},
                          RobotSensors{}, targets);
    auto now = emulated.statuses();
    const bool keyed = std::all_of(now.begin(), now.end(), [](const ModuleStatus& m) { return m.key.has_value(); });
    stable = keyed && now == found ? stable + 1 : 0;
    found = std::move(now);
  }
  ASSERT_EQ(stable, 5) << "the modules' keys did not settle in " << step << " communication steps";
  ASSERT_EQ(found.size(), cpp.modules.size());
  for (size_t i = 0; i < found.size(); ++i) {
    SCOPED_TRACE("module " + std::to_string(i));
    const ModuleStatus& c = cpp.modules[i];
    ASSERT_TRUE(c.key && c.localId);
    EXPECT_EQ(found[i].key, c.key);
    EXPECT_EQ(found[i].configuration, c.configuration);
    EXPECT_EQ(found[i].localId, c.localId);
    EXPECT_EQ(found[i].role, c.role);
    EXPECT_EQ(found[i].isHead, c.isHead);
    EXPECT_EQ(found[i].discoveredStep, c.discoveredStep);
    EXPECT_EQ(found[i].gait, c.gait);
  }
}

std::vector<std::string> shippedRobots() {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(kSource / "robots"))
    if (entry.path().extension() == ".xml") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Robots, EmulatedShippedRobot, ::testing::ValuesIn(shippedRobots()),
                         [](const ::testing::TestParamInfo<std::string>& robot) {
                           std::string name = robot.param;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

TEST(EmulatedShippedRobots, AreTheRobotsFolder) {
  EXPECT_GE(shippedRobots().size(), 6u);  // a robots/ folder read wrongly would leave no ctest
}

// Frame by frame, the joint targets of the emulated modules (their servo pulses, read as the
// simulator reads them) against the C++ module program's, in lock step on exact clocks: both run the
// same table's sinusoid on the same time. The firmware writes a new pulse every 20 ms servo frame
// (its gait's time at frame m is m × 20 ms; in a communication frame after the communication step,
// up to 14 ms into the frame) and the C++ controller a target every 5 ms control step, so each
// frame's pulse, read at the frame's last control step (15 ms in), is compared with the C++ target
// at the frame's own time. The pulse has 0.5 µs steps over the 1856 µs of 180°, 0.0485° a step: a
// rounded pulse is within half a step (0.0243°) of its angle, and the firmware's float arithmetic
// adds about 1e-4°. The statuses agree on where each module's gait came from.
constexpr double kPulsePrecisionDeg = 0.5 * 0.5 * 180.0 / (2400 - 544) + 1e-3;

void expectCppJointTargets(const RobotPtr& robot, const ModuleProgramSetup& setup, const std::filesystem::path& elf,
                           double seconds, double toleranceDeg, const std::string& what) {
  SCOPED_TRACE(what);
  constexpr double kDt = 0.005;
  constexpr long kStepsPerFrame = 4, kStepsPerCommunication = 20;
  HormoneController cpp(robot, setup);
  app::EmulatedModulesController emulated(robot, app::emulatedModulesSetup(*robot, elf, 0, 1, setup.defaultGait));
  const auto n = static_cast<size_t>(robot->moduleCount());
  std::vector<double> cppTargets(n), cppAtFrame(n), emulatedTargets(n);
  std::vector<int> compared(n, 0);
  double largest = 0;
  const long steps = std::lround(seconds / kDt);
  for (long k = 0; k < steps; ++k) {
    const ControlTick tick{k, static_cast<double>(k) * kDt, kDt};
    if (k % kStepsPerCommunication == 0) cpp.communicate(k / kStepsPerCommunication, tick, RobotSensors{});
    cpp.jointTargets(tick, RobotSensors{}, cppTargets);
    if (k % kStepsPerCommunication == 0) cpp.deliver(k / kStepsPerCommunication);
    emulated.jointTargets(tick, RobotSensors{}, emulatedTargets);
    if (k % kStepsPerFrame == 0) cppAtFrame = cppTargets;
    if (k % kStepsPerFrame != kStepsPerFrame - 1) continue;
    const auto statuses = emulated.statuses();
    for (size_t i = 0; i < n; ++i) {
      // The firmware has its parameters one communication step after the C++ module (its first
      // step ends at 100 ms, the C++ one at 0): compare where both drive their joints.
      if (!statuses[i].parameters || !cpp.status(i).parameters) continue;
      EXPECT_NEAR(emulatedTargets[i], cppAtFrame[i], toleranceDeg)
          << "module " << i << ", the frame at " << tick.time - (kStepsPerFrame - 1) * kDt << " s";
      largest = std::max(largest, std::abs(emulatedTargets[i] - cppAtFrame[i]));
      ++compared[i];
    }
  }
  const int frames = static_cast<int>(steps / kStepsPerFrame);
  const auto statuses = emulated.statuses();
  for (size_t i = 0; i < n; ++i) {
    EXPECT_GT(compared[i], frames - 50) << "module " << i << " ran no gait";
    EXPECT_EQ(statuses[i].gait, cpp.status(i).gait) << "module " << i;
  }
  ::testing::Test::RecordProperty("largest_difference_deg", std::to_string(largest));
}

ModuleProgramSetup shippedSetup() {
  return ModuleProgramSetup{Protocol::tree(), shippedTreeGaits()};
}

TEST(EmulatedModules, JointTargetsAreTheCppProgramsFrameByFrame) {
  const RobotPtr tripod = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  expectCppJointTargets(tripod, shippedSetup(), kElf, 3.0, kPulsePrecisionDeg, "tripod, its table");
  // A shape without a table: the default gait, the shipped rule every module evaluates at its place.
  expectCppJointTargets(randomTree(9, 4, cad::defaultModule()), shippedSetup(), kElf, 3.0, kPulsePrecisionDeg,
                        "random tree of 9, the default gait");
}

// The firmware as --emulate-modules builds it for a run: its tables, its gait model, its rule.
struct RunFirmware {
  testing::TempDir dir{"hormodular-emulated-rule"};
  app::ModuleFirmwareBuild build;
  explicit RunFirmware(const ModuleProgramSetup& setup)
      : build(app::buildModuleFirmware(*setup.gaits, *setup.gaitModel, "(test)", dir.path() / "module.hex",
                                       dir.path() / "module.elf", *setup.defaultRule)) {}
};

std::shared_ptr<const GaitLibrary> noTables() {
  auto library = std::make_shared<GaitLibrary>();
  library->protocol = Protocol::tree();
  return library;
}

// The rule's joint targets within 0.1° of the C++ program's: the rule in float, and a lag that
// rounds the other way to 1/65536 turn moves a phase by 0.0055°.
constexpr double kRuleToleranceDeg = 0.1;

TEST(EmulatedModules, ADefaultRuleWithHiddenUnitsGivesTheCppJointTargets) {
  ModuleProgramSetup setup{Protocol::tree(), noTables()};
  setup.gaitModel = gaitModels().get("cpg");
  setup.defaultRule = std::make_shared<const ModuleRule>(testing::randomRule(8, 11));
  const RunFirmware firmware(setup);
  expectCppJointTargets(loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot, setup, firmware.build.elf, 3.0,
                        kRuleToleranceDeg, "tripod, no table");
  expectCppJointTargets(randomTree(9, 4, cad::defaultModule()), setup, firmware.build.elf, 3.0, kRuleToleranceDeg,
                        "random tree of 9");
}

// `--gait-model rule:FILE`: every module runs the rule, tables or not (status gait "rule").
TEST(EmulatedModules, ARuleEverywhereGivesTheCppJointTargets) {
  ModuleProgramSetup setup = shippedSetup();
  setup.gaitModel = std::make_shared<const RuleGaitModel>(
      std::make_shared<const ModuleRule>(testing::randomRule(8, 31)), "random.txt");
  const RunFirmware firmware(setup);
  EXPECT_EQ(firmware.build.configurations, 0u);  // it consults no table
  for (const auto& [name, robot] :
       {std::pair{std::string("tripod"), loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot},
        std::pair{std::string("random tree of 9"), randomTree(9, 4, cad::defaultModule())}}) {
    expectCppJointTargets(robot, setup, firmware.build.elf, 3.0, kRuleToleranceDeg, name);
    app::EmulatedModulesController emulated(robot, app::emulatedModulesSetup(*robot, firmware.build.elf, 0, 1, true));
    std::vector<double> targets(static_cast<size_t>(robot->moduleCount()));
    emulated.jointTargets(ControlTick{30, 1.5, 0.005}, RobotSensors{}, targets);
    for (const ModuleStatus& s : emulated.statuses()) EXPECT_EQ(s.gait, GaitOrigin::Rule) << name;
  }
}

// A rule of 8 hidden units (261 weights) in the ATmega2560's flash, evaluated once per change of a
// module's place; its cost is counted on the MCU (bench/module-emulation.sh prints it).
TEST(EmulatedModules, ARuleOfEightHiddenUnitsFitsTheAtmega2560) {
  ModuleProgramSetup setup = shippedSetup();
  setup.gaitModel = std::make_shared<const RuleGaitModel>(
      std::make_shared<const ModuleRule>(testing::randomRule(8, 31)), "random.txt");
  const RunFirmware firmware(setup);
  EXPECT_EQ(firmware.build.ruleHidden, 8);
  EXPECT_EQ(firmware.build.ruleBytes, 4u * static_cast<size_t>(ModuleRule::parameterCount(8)));
  EXPECT_LT(firmware.build.flashBytes, app::kModuleFlashBytes);
  EXPECT_LT(firmware.build.ramBytes, app::kModuleRamBytes / 2);  // the rest is the stack's
  const RobotPtr tripod = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  EmulatedModules emulated(app::emulatedModulesSetup(*tripod, firmware.build.elf, 0, 1, true));
  emulated.advanceTo(2.0);
  for (int i = 0; i < tripod->moduleCount(); ++i) {
    const auto s = emulated.status(i);
    EXPECT_EQ(s.origin, EmulatedModuleStatus::kOriginRule) << i;
    EXPECT_GE(s.ruleEvaluations, 1u) << i;
    EXPECT_LE(s.ruleEvaluations, 3u) << i;  // once per change of place, not every step
    EXPECT_GT(s.busiestRuleCycles, 0u) << i;
  }
}

TEST(EmulatedModules, TheTripodsModulesRunTheirTablesGait) {
  const RobotPtr tripod = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  EmulatedModules emulated(app::emulatedModulesSetup(*tripod, kElf, 0, 1, true));
  emulated.advanceTo(1.0);
  std::vector<double> low(7, 1e9), high(7, -1e9);
  for (double t = 1.0; t < 2.0; t += 0.02) {
    emulated.advanceTo(t);
    for (int i = 0; i < 7; ++i) {
      const auto target = emulated.jointTargetDeg(i);
      ASSERT_TRUE(target) << i;
      low[static_cast<size_t>(i)] = std::min(low[static_cast<size_t>(i)], *target);
      high[static_cast<size_t>(i)] = std::max(high[static_cast<size_t>(i)], *target);
    }
  }
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(emulated.status(i).origin, 1) << i;                                      // from the table
    EXPECT_GT(high[static_cast<size_t>(i)] - low[static_cast<size_t>(i)], 10.0) << i;  // it swings
  }
}

TEST(EmulatedModules, ACutLinkIsNoticedAndTheRobotSplits) {
  const RobotPtr tripod = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  auto setup = app::emulatedModulesSetup(*tripod, kElf, 0, 1, true);
  EmulatedModules emulated(setup);
  emulated.advanceTo(1.5);
  const auto before = emulated.status(setup.links.front().b).signature;
  emulated.setLinkConnected(0, false);
  emulated.advanceTo(4.0);
  EXPECT_NE(emulated.status(setup.links.front().b).signature, before);
}

// Noise on a live link: garbage, a frame with a flipped bit, a frame cut off by silence. Each bad
// frame is dropped and counted by the module's firmware, and nothing it said is acted on.
TEST(EmulatedModules, GarbageCorruptAndCutOffFramesAreDroppedAndCounted) {
  const RobotPtr tripod = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  const auto setup = app::emulatedModulesSetup(*tripod, kElf, 0, 1, true);
  EmulatedModules emulated(setup);
  emulated.advanceTo(1.5);
  const auto link = setup.links.front();
  const auto before = emulated.status(link.a);
  ASSERT_TRUE(before.key);
  // A tree-head frame that would give module a another signature and key, with its CRC broken.
  std::vector<std::uint8_t> forged = {0xA5, 5, static_cast<std::uint8_t>(link.cb), 16};
  for (int i = 0; i < 16; ++i) forged.push_back(0x11);
  forged.push_back(0x00);  // not its CRC
  emulated.inject(link.a, link.ca, forged);
  emulated.advanceTo(1.52);
  emulated.inject(link.a, link.ca, {0x00, 0xff, 0x13});                             // garbage, no sync
  emulated.inject(link.a, link.ca, {0xA5, 1, static_cast<std::uint8_t>(link.cb)});  // cut off: silence follows
  emulated.advanceTo(2.5);
  const auto after = emulated.status(link.a);
  EXPECT_EQ(after.framesDropped, before.framesDropped + 2);  // the forged one and the cut-off one
  EXPECT_EQ(after.key, before.key);
  EXPECT_EQ(after.signature, before.signature);
}

TEST(EmulatedModules, RefusesWhatIsNotTheModuleFirmware) {
  const RobotPtr tripod = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  auto setup = app::emulatedModulesSetup(*tripod, kSource / "README.md", 0, 1, true);
  EXPECT_THROW({ EmulatedModules e(setup); }, Error);
  // An ATmega328P board's firmware (its ELF names no MCU): it never makes a communication step.
  setup.firmware = std::filesystem::path(HORMODULAR_MASTER_ELF);
  EmulatedModules wrong(setup);
  try {
    wrong.advanceTo(1.5);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("emulated module 0: its firmware made no communication step from 0"),
              std::string::npos)
        << e.what();
  }
}

// `simulate --emulate-modules`: the tripod's seven MCUs find the C++ keys through their UARTs and
// walk it within 1 % of the C++ module program's speed over the 30 s of docs/hardware.md's table
// (measured: 12.395 against 12.367 cm/s, +0.2 %).
TEST(EmulatedModulesCli, SimulateWalksTheTripodAsTheCppProgramDoes) {
  const std::string tripod = (kSource / "robots/multidof-7-tripod.xml").string() + " --gaits " +
                             (kSource / "gaits/tree").string() + " --time 30 --json";
  const auto emulated = testing::runCli("simulate " + tripod + " --emulate-modules");
  ASSERT_EQ(emulated.exitCode, 0) << emulated.out;
  const auto e = nlohmann::json::parse(emulated.out);
  const auto c = nlohmann::json::parse(testing::runCli("simulate " + tripod).out);
  EXPECT_EQ(e["controller"], "emulated-modules");
  EXPECT_EQ(e["emulated"]["mcu"], "ATmega2560");
  EXPECT_EQ(e["emulated"]["keys_as_cpp"], true);
  EXPECT_EQ(e["emulated"]["frames_dropped"], 0);
  EXPECT_GT(e["emulated"]["flash_bytes"].get<int>(), 1000);
  EXPECT_LT(e["emulated"]["flash_bytes"].get<int>(), 262144);
  EXPECT_LT(e["emulated"]["ram_bytes"].get<int>(), 8192);
  EXPECT_LT(e["emulated"]["cycles_per_communication_step"].get<int>(), 1600000);
  ASSERT_EQ(e["emulated"]["modules"].size(), 7u);
  for (size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(e["emulated"]["modules"][i]["key"], c["modules"][i]["key"]) << i;
    EXPECT_EQ(e["emulated"]["modules"][i]["gait"], "table") << i;
  }
  const double speed = c["speed_cm_s"].get<double>();
  EXPECT_GT(speed, 5.0);
  EXPECT_NEAR(e["speed_cm_s"].get<double>(), speed, 0.01 * speed);
}

// A scenario on emulated modules: the detach cuts the link's wires and the attach wires the new
// pair (the moved part's IMUs read their new orientation); what the modules then find is what the
// C++ controller's modules find in the same scenario.
TEST(EmulatedModulesCli, ScenariosCutAndWireTheLinksAsTheCppControllerSeesThem) {
  const std::string run = "simulate " + (kSource / "robots/multidof-7-tripod.xml").string() + " --gaits " +
                          (kSource / "gaits/tree").string() + " --gaits " +
                          (kSource / "gaits/reconfiguration").string() + " --json --scenario ";
  for (const std::string& scenario : {(kSource / "scenarios/tripod-loses-tail.txt").string() + " --time 14",
                                      (kSource / "scenarios/move-tail-tip.txt").string() + " --time 8"}) {
    SCOPED_TRACE(scenario);
    const std::string command = run + scenario;
    const auto emulated = testing::runCli(command + " --emulate-modules");
    ASSERT_EQ(emulated.exitCode, 0) << emulated.out;
    const auto e = nlohmann::json::parse(emulated.out);
    const auto c = nlohmann::json::parse(testing::runCli(command).out);
    EXPECT_EQ(e["emulated"]["keys_as_cpp"], true);
    ASSERT_EQ(e["events"].size(), c["events"].size());
    for (size_t i = 0; i < c["events"].size(); ++i) {
      EXPECT_EQ(e["events"][i]["configuration"], c["events"][i]["configuration"]) << i;
      EXPECT_TRUE(e["events"][i]["noticed_step"].is_number()) << i;
      EXPECT_TRUE(e["events"][i]["rediscovered_step"].is_number()) << i;
    }
    EXPECT_GT(e["speed_cm_s"].get<double>(), 1.0);
  }
}

// `--gait-model rule:FILE` in the module firmware: the host build (--program firmware) and the
// emulated MCUs run the rule in every module, as the C++ program does (gait "rule").
TEST(EmulatedModulesCli, ARuleFileRunsInTheFirmwareAndOnEmulatedMcus) {
  testing::TempDir dir("hormodular-emulated-rule-cli");
  const auto rule = testing::writeRule(testing::randomRule(8, 5), dir.path() / "rule.txt");
  const std::string run = "simulate " + (kSource / "robots/multidof-7-tripod.xml").string() + " --gaits " +
                          (kSource / "gaits/tree").string() + " --time 3 --json --gait-model rule:" + rule.string();
  const auto cpp = testing::runCli(run);
  const auto firmware = testing::runCli(run + " --program firmware");
  const auto emulated = testing::runCli(run + " --emulate-modules");
  ASSERT_EQ(cpp.exitCode, 0) << cpp.out;
  ASSERT_EQ(firmware.exitCode, 0) << firmware.out;
  ASSERT_EQ(emulated.exitCode, 0) << emulated.out;
  const auto c = nlohmann::json::parse(cpp.out), f = nlohmann::json::parse(firmware.out),
             e = nlohmann::json::parse(emulated.out);
  ASSERT_EQ(c["modules"].size(), 7u);
  ASSERT_EQ(f["modules"].size(), 7u);
  ASSERT_EQ(e["emulated"]["modules"].size(), 7u);
  for (size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(c["modules"][i]["gait"], "rule") << i;
    EXPECT_EQ(f["modules"][i]["gait"], "rule") << i;
    EXPECT_EQ(e["emulated"]["modules"][i]["gait"], "rule") << i;
    EXPECT_EQ(f["modules"][i]["key"], c["modules"][i]["key"]) << i;
  }
  EXPECT_EQ(e["emulated"]["keys_as_cpp"], true);
  EXPECT_EQ(e["emulated"]["rule_hidden_units"], 8);
  EXPECT_GT(e["emulated"]["cycles_per_rule_evaluation"].get<int>(), 0);
  EXPECT_GE(e["emulated"]["rule_evaluations"].get<int>(), 7);
}

TEST(EmulatedModulesCli, RefusesWhatTheModulesCannotDo) {
  testing::TempDir dir("hormodular-emulated-scenario");
  const auto lossy = dir.path() / "lossy.txt";
  std::ofstream(lossy) << "1 loss 0 back 0.5\n";
  const auto badRule = dir.path() / "bad-rule.txt";
  std::ofstream(badRule) << "hormodular-rule 2\n";
  const std::string tripod = (kSource / "robots/multidof-7-tripod.xml").string();
  const std::string tree = " --gaits " + (kSource / "gaits/tree").string();
  const std::pair<std::string, std::string> cases[] = {
      {"simulate " + tripod + " --emulate-modules --gaits " + (kSource / "gaits/thesis").string(),
       "--emulate-modules: the module firmware speaks the tree protocol, not the thesis protocol"},
      {"simulate " + tripod + tree + " --emulate-modules --gait-model cpg-feedback",
       "--emulate-modules: the module firmware runs the sinusoid, cpg or rule:FILE gait model, not cpg-feedback"},
      {"simulate " + tripod + tree + " --emulate-modules --loss 0.1",
       "--emulate-modules: the links are the modules' own UART wires"},
      {"simulate " + tripod + tree + " --emulate-modules --program firmware", "it does not take --program"},
      // A rule file that is not one is refused as it is without the firmware, naming it and its line.
      {"simulate " + tripod + tree + " --emulate-modules --gait-model rule:" + badRule.string(),
       badRule.string() + ":1: \"hormodular-rule 2\": this hormodular reads rules of version 1"},
      {"simulate " + tripod + tree + " --program firmware --gait-model rule:" + badRule.string(),
       badRule.string() + ":1: \"hormodular-rule 2\": this hormodular reads rules of version 1"},
      {"simulate " + tripod + tree + " --emulate-modules --imu-noise 5", "--imu-noise does not apply"},
      {"simulate " + tripod + tree + " --emulate-modules --time 3 --scenario " + lossy.string(),
       "lossy.txt:1: a loss event: with --emulate-modules the links are the modules' own wires"},
      {"simulate " + tripod + " --emulate-modules --open-loop --params " + (kSource / "gaits/thesis").string() +
           "/multidof-7-tripod.genotype",
       "a module program runs in the hormone controller, not with --open-loop"},
  };
  for (const auto& [command, expected] : cases) {
    const auto r = testing::runCli(command.find("--time") == std::string::npos ? command + " --time 1" : command);
    EXPECT_EQ(r.exitCode, 1) << command << "\n" << r.out;
    EXPECT_NE(r.out.find(expected), std::string::npos) << command << "\n" << r.out;
  }
}

}  // namespace
}  // namespace hormodular
