// SPDX-License-Identifier: GPL-3.0-or-later
// The tree protocol on the shipped robots and on robots built in code; the controller seam.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <numeric>
#include <queue>
#include <random>
#include <set>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/keyed_gait.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "test_names.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;
const char* const kShipped[] = {"kusanagi-2.xml", "multidof-7-tripod.xml", "multidof-9-quad.xml", "multidof-11-2.xml"};

RobotPtr robot(const std::string& file) {
  return loadRobotFile(kSource / "robots" / file).robot;
}

ProtocolOutcome tree(const RobotPtr& r) {
  return runProtocolDry(r, ModuleProgramSetup{Protocol::tree(), nullptr});
}

// A robot built in code as a user bolts it: connections with their mating rotation, orientations
// left to the robot file reader to derive.
class Builder {
 public:
  explicit Builder(Orientation first = {}) { draft_.modules.push_back({0, first, {}, 0}); }
  int attach(int parent, Connector parentConnector, Connector own, int rotation) {
    const int child = static_cast<int>(draft_.modules.size());
    draft_.modules.push_back({child, std::nullopt, {}, 0});
    draft_.modules[static_cast<size_t>(parent)].connections.push_back({parentConnector, child, own, rotation, 0});
    draft_.modules[static_cast<size_t>(child)].connections.push_back({own, parent, parentConnector, std::nullopt, 0});
    return child;
  }
  RobotPtr build(const std::string& name) {
    draft_.name = name;
    draft_.sourceFile = name;
    return RobotDescription::validate(draft_);
  }

 private:
  RobotDraft draft_;
};

void expectSoundDiscovery(const RobotPtr& r) {
  const ProtocolOutcome outcome = tree(r);
  ASSERT_TRUE(outcome.configuration.has_value()) << r->name();
  std::set<GaitTable::Key> keys;
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    ASSERT_TRUE(outcome.modules[i].key.has_value()) << r->name() << " module " << i;
    EXPECT_EQ(outcome.modules[i].configuration, outcome.configuration) << r->name() << " module " << i;
    EXPECT_LE(*outcome.modules[i].key, kMaxTreeKey);
    keys.insert(*outcome.modules[i].key);
  }
  EXPECT_EQ(keys.size(), outcome.modules.size()) << r->name() << ": every key unique";
  ASSERT_TRUE(outcome.discoverySteps.has_value());
  EXPECT_LE(*outcome.discoverySteps, 2 * treeRadius(*r) + 1) << r->name();
  EXPECT_LE(outcome.maxPayloadBytes, kMaxPayloadBytes);
  EXPECT_EQ(std::count_if(outcome.modules.begin(), outcome.modules.end(), [](const auto& m) { return m.isHead; }), 1);
}

class ShippedRobot : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedRobot, EveryModuleGetsItsOwnKeyWithinTwiceTheRadius) {
  expectSoundDiscovery(robot(GetParam()));
}

TEST_P(ShippedRobot, KeysAndSignatureDoNotDependOnTheNumbering) {
  const auto original = robot(GetParam());
  const ProtocolOutcome before = tree(original);
  std::vector<int> order(static_cast<size_t>(original->moduleCount()));
  std::iota(order.begin(), order.end(), 0);
  for (unsigned seed : {1u, 2u, 3u}) {
    std::shuffle(order.begin(), order.end(), std::mt19937(seed));
    const ProtocolOutcome after = tree(renumbered(*original, order));
    EXPECT_EQ(after.configuration, before.configuration);
    for (size_t i = 0; i < order.size(); ++i)
      EXPECT_EQ(after.modules[static_cast<size_t>(order[i])].key, before.modules[i].key) << "module " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, ShippedRobot, ::testing::ValuesIn(kShipped),
                         [](const auto& info) { return hormodular::testing::testName(info.param); });

// Random trees of 5 to 100 modules, built as a user bolts modules together (orientations derived
// from the connections): unique keys within 2·radius + 1 steps and 16-byte hormones; the same keys
// and signature whatever the numbering; a different signature for every different robot.
TEST(TreeProtocol, RandomTreesFromFiveToAHundredModules) {
  std::set<std::uint64_t> signatures;
  int robots = 0;
  for (int n : {5, 8, 13, 21, 34, 55, 100})
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      const auto r = randomTree(n, seed, cad::defaultModule());
      SCOPED_TRACE("tree of " + std::to_string(n) + ", seed " + std::to_string(seed));
      expectSoundDiscovery(r);
      const ProtocolOutcome before = tree(r);
      const auto order = randomPermutation(n, seed + 100);
      const ProtocolOutcome after = tree(renumbered(*r, order));
      EXPECT_EQ(after.configuration, before.configuration);
      for (size_t i = 0; i < order.size(); ++i)
        EXPECT_EQ(after.modules[static_cast<size_t>(order[i])].key, before.modules[i].key);
      signatures.insert(*before.configuration);
      ++robots;
    }
  EXPECT_EQ(signatures.size(), static_cast<size_t>(robots));
}

TEST(TreeProtocol, SnakesDiscoverInTwiceTheirRadius) {
  for (int n : {2, 3, 10, 51, 100}) {
    SCOPED_TRACE("snake of " + std::to_string(n));
    expectSoundDiscovery(snake(n));
    EXPECT_EQ(tree(snake(n)).discoverySteps, 2 * treeRadius(*snake(n)));
  }
}

TEST(TreeProtocol, TheThesisRobotsDiscoverInTheThesisSteps) {
  EXPECT_EQ(tree(robot("multidof-7-tripod.xml")).discoverySteps, 4);
  EXPECT_EQ(tree(robot("multidof-9-quad.xml")).discoverySteps, 4);
  EXPECT_EQ(tree(robot("multidof-11-2.xml")).discoverySteps, 6);
  EXPECT_EQ(tree(robot("multidof-11-2.xml")).headModule, 1);  // the spine's middle is the centre
}

TEST(TreeProtocol, DifferentRobotsHaveDifferentSignatures) {
  std::set<std::uint64_t> signatures;
  for (const char* file : kShipped) signatures.insert(*tree(robot(file)).configuration);
  // A snake, and the same snake with one module bolted with another rotation.
  for (int rotation = 0; rotation < 4; ++rotation) {
    Builder snake;
    const int m1 = snake.attach(0, Connector::Front, Connector::Back, 0);
    const int m2 = snake.attach(m1, Connector::Front, Connector::Back, rotation);
    snake.attach(m2, Connector::Front, Connector::Back, 0);
    signatures.insert(*tree(snake.build("snake")).configuration);
  }
  // A leg moved to another connector of the tripod's centre.
  Builder tripod({0, 0, 180});
  for (Connector c : {Connector::Right, Connector::Back, Connector::Front})
    tripod.attach(tripod.attach(0, c, Connector::Back, 1), Connector::Front, Connector::Back, 3);
  signatures.insert(*tree(tripod.build("moved leg")).configuration);
  EXPECT_EQ(signatures.size(), 4u + 4u + 1u);
}

// Two halves that can be swapped: 0-1 back to back with 2-3. The tie between the two centres is
// broken by how the halves lie, so every module still gets its own key, whatever the numbering.
TEST(TreeProtocol, InterchangeableHalvesStillGiveUniqueKeys) {
  Builder b;
  const int other = b.attach(0, Connector::Back, Connector::Back, 0);
  b.attach(0, Connector::Front, Connector::Back, 0);
  b.attach(other, Connector::Front, Connector::Back, 0);
  const auto halves = b.build("halves");
  expectSoundDiscovery(halves);
  const ProtocolOutcome before = tree(halves);
  const ProtocolOutcome swapped = tree(renumbered(*halves, {1, 0, 3, 2}));
  EXPECT_EQ(swapped.configuration, before.configuration);
  const size_t mirror[] = {1, 0, 3, 2};
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(swapped.modules[mirror[i]].key, before.modules[i].key);
}

TEST(TreeProtocol, AModuleAloneIsItsOwnRoot) {
  expectSoundDiscovery(Builder().build("one"));
}

TEST(TreeProtocol, UnknownConfigurationRunsTheDefaultGaitOrHoldsStill) {
  const auto r = robot("multidof-7-tripod.xml");
  auto gaits = std::make_shared<GaitLibrary>(readGaitLibrary(kSource / "gaits/tree", {}, nullptr));
  gaits->tables.erase(*tree(r).configuration);
  for (bool defaultGait : {false, true}) {
    ModuleProgramSetup setup{Protocol::tree(), gaits};
    setup.defaultGait = defaultGait;
    HormoneController controller(r, setup);
    MujocoSimulation sim(MujocoModel::build(r, {}));
    RunOptions options;
    options.duration = 4;
    const double distance = *runController(sim, controller, options).distance;
    if (defaultGait)
      EXPECT_GT(distance, 0.04);  // ≥ 1 cm/s
    else
      EXPECT_LT(distance, 1e-3);
    for (const auto& m : controller.statuses()) {
      EXPECT_TRUE(m.key.has_value());
      EXPECT_EQ(m.parameters.has_value(), defaultGait);
    }
  }
}

TEST(TreeProtocol, EvolvedGaitsKeyedForTheTreeRunWhatTheGenotypeSays) {
  for (const char* name : {"multidof-7-tripod", "multidof-9-quad", "multidof-11-2"}) {
    const auto r = robot(std::string(name) + ".xml");
    const Genotype genotype =
        readGenotype(kSource / "gaits/tree" / (std::string(name) + ".genotype"), r->moduleCount(), nullptr);
    const auto gaits = std::make_shared<GaitLibrary>(readGaitLibrary(kSource / "gaits/tree", {}, nullptr));
    const ProtocolOutcome outcome = runProtocolDry(r, {Protocol::tree(), gaits});
    for (size_t i = 0; i < outcome.modules.size(); ++i)
      EXPECT_EQ(outcome.modules[i].parameters, genotype.modules[i]) << name;
    EXPECT_EQ(gaits->frequencies.find(*outcome.configuration), genotype.frequency);
    EXPECT_EQ(gaits->robotNames.at(*outcome.configuration), r->name());
  }
}

// The simulated IMU: up to 30 degrees of noise the rounded orientations are the true ones.
TEST(SimulatedImu, NoiseUpTo30DegreesChangesNothing) {
  const auto r = robot("multidof-11-2.xml");
  const auto model = MujocoModel::build(r, {});
  MujocoSimulation sim(model);
  std::vector<Orientation> truth;
  for (const auto& m : r->modules()) truth.push_back(m.orientation);
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto readings = readImu(sim.modulePoses(), {}, {30, seed});
    ASSERT_EQ(readings.size(), truth.size());
    for (size_t i = 0; i < truth.size(); ++i) {
      EXPECT_EQ(readings[i].orientation.rotation(), truth[i].rotation()) << "seed " << seed << " module " << i;
      EXPECT_TRUE(readings[i].trusted);
      EXPECT_LE(readings[i].errorDeg, 30.0 + 1e-9);
    }
  }
  EXPECT_EQ(readImu(sim.modulePoses(), {}, {30, 4}), readImu(sim.modulePoses(), {}, {30, 4}));  // seeded
  EXPECT_NE(readImu(sim.modulePoses(), {}, {30, 4}), readImu(sim.modulePoses(), {}, {30, 5}));
}

// Two quarter-turn orientations are at least 90° apart, so a reading θ away from the truth rounds to
// the truth while θ < 45°; past 45° it can round to a wrong one, which then lies at least 90° − θ
// from the reading — more than the 30° trust limit while θ < 60°. So below 45° no reading is
// wrong, and past it the wrong ones are exactly among those the module says it cannot trust.
TEST(SimulatedImu, PastFortyFiveDegreesAWrongReadingSaysItCannotBeTrusted) {
  const auto r = robot("multidof-11-2.xml");
  MujocoSimulation sim(MujocoModel::build(r, {}));
  std::vector<Orientation> truth;
  for (const auto& m : r->modules()) truth.push_back(m.orientation);
  int wrongBelow45 = 0, wrongPast45 = 0, wrongButTrusted = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const auto below = readImu(sim.modulePoses(), {}, {44, seed});
    const auto past = readImu(sim.modulePoses(), {}, {59, seed});
    for (size_t i = 0; i < truth.size(); ++i) {
      wrongBelow45 += below[i].orientation.rotation() != truth[i].rotation();
      const bool wrong = past[i].orientation.rotation() != truth[i].rotation();
      wrongPast45 += wrong;
      wrongButTrusted += wrong && past[i].trusted;
    }
  }
  EXPECT_EQ(wrongBelow45, 0);
  EXPECT_GT(wrongPast45, 0) << "59° of noise should round some readings wrong";
  EXPECT_EQ(wrongButTrusted, 0);
  // Without poses (the real robot) the file's orientations are read, exactly.
  const std::vector<Orientation> file{{0, 0, 180}, {0, 90, 0}};
  const auto readings = readImu({}, file, {60, 1});
  EXPECT_EQ(readings[1].orientation, file[1]);
  EXPECT_TRUE(readings[1].trusted);
}

TEST(SimulatedImu, DiscoveryWithThirtyDegreesOfNoiseIsUnchanged) {
  const auto r = robot("multidof-7-tripod.xml");
  const auto gaits = std::make_shared<GaitLibrary>(readGaitLibrary(kSource / "gaits/tree", {}, nullptr));
  const auto model = MujocoModel::build(r, {});
  auto run = [&](double noise, std::uint64_t seed) {
    MujocoSimulation sim(model);
    HormoneController controller(r, {Protocol::tree(), gaits});
    RunOptions options;
    options.duration = 1.0;
    options.imu = {noise, seed};
    runController(sim, controller, options);
    std::vector<std::optional<GaitTable::Key>> keys;
    for (const auto& m : controller.statuses()) keys.push_back(m.key);
    return std::pair{keys, controller.discoverySteps()};
  };
  const auto clean = run(0, 1);
  EXPECT_EQ(clean.second, 4);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) EXPECT_EQ(run(30, seed), clean) << "seed " << seed;
}

// A gait model is one class and one add(): here a triangle wave through the same A O Φ.
class TriangleOscillator final : public Oscillator {
 public:
  TriangleOscillator(OscillatorParams p, double f) : p_(p), f_(f) {}
  double advance(double t) override { return angleAt(t); }
  double angleAt(double t) const {
    const double x = std::fmod(f_ * t + p_.phase / 360.0, 1.0);
    return clampJoint(p_.offset + p_.amplitude * (4 * std::abs(x - 0.5) - 1));
  }
  std::unique_ptr<Oscillator> clone() const override { return std::make_unique<TriangleOscillator>(*this); }

 private:
  OscillatorParams p_;
  double f_;
};
class TriangleGaitModel final : public GaitModel {
 public:
  std::string name() const override { return "triangle"; }
  std::string help() const override { return "a triangle wave of A O Φ"; }
  std::unique_ptr<Oscillator> make(const OscillatorParams& p, double f, std::optional<double>) const override {
    return std::make_unique<TriangleOscillator>(p, f);
  }
};
class NamedGaitModel final : public GaitModel {
 public:
  NamedGaitModel(std::string name, std::string help) : name_(std::move(name)), help_(std::move(help)) {}
  std::string name() const override { return name_; }
  std::string help() const override { return help_; }
  std::unique_ptr<Oscillator> make(const OscillatorParams& p, double f, std::optional<double>) const override {
    return std::make_unique<TriangleOscillator>(p, f);
  }

 private:
  std::string name_, help_;
};

TEST(GaitModels, ANewModelIsOneClassAndOneRegistration) {
  static const bool registered = [] {
    registerGaitModel(std::make_shared<TriangleGaitModel>());
    return true;
  }();
  ASSERT_TRUE(registered);
  const auto& models = gaitModels();
  EXPECT_EQ(models.names(), (std::vector<std::string>{"cpg", "cpg-feedback", "sinusoid", "triangle"}));
  EXPECT_NE(models.helpText().find("triangle: a triangle wave of A O Φ"), std::string::npos);
  // A name given twice, an empty name, a name no command line can carry, a model without help: refused.
  EXPECT_THROW(registerGaitModel(std::make_shared<TriangleGaitModel>()), Error);
  EXPECT_THROW(registerGaitModel(std::make_shared<NamedGaitModel>("", "no name")), Error);
  EXPECT_THROW(registerGaitModel(std::make_shared<NamedGaitModel>("two words", "spaced")), Error);
  EXPECT_THROW(registerGaitModel(std::make_shared<NamedGaitModel>("quiet", "")), Error);
  EXPECT_THROW(registerGaitModel(nullptr), Error);
  EXPECT_FALSE(models.contains("quiet"));
  const Genotype genotype{{{40, 5, 0}, {20, 0, 90}}, 1.0};
  OpenLoopController triangle(genotype, models.get("triangle")), sinusoid(genotype, models.get("sinusoid"));
  std::vector<double> a(2), b(2);
  triangle.jointTargets({0, 0.0, 0.005}, {}, a);
  EXPECT_DOUBLE_EQ(a[0], 45.0);  // the triangle's peak at phase 0
  triangle.jointTargets({0, 0.25, 0.002}, {}, a);
  sinusoid.jointTargets({0, 0.25, 0.002}, {}, b);
  EXPECT_DOUBLE_EQ(a[0], 5.0);
  EXPECT_DOUBLE_EQ(b[0], 45.0);
  EXPECT_THROW(models.get("square"), Error);

  // The hormone controller's modules run the chosen model too.
  const auto r = robot("multidof-7-tripod.xml");
  const auto gaits = std::make_shared<GaitLibrary>(readGaitLibrary(kSource / "gaits/tree", {}, nullptr));
  HormoneController withTriangles(r, {Protocol::tree(), gaits, models.get("triangle")});
  for (long k = 0; k < 8; ++k) {
    withTriangles.communicate(k, {}, {});
    withTriangles.deliver(k);
  }
  std::vector<double> targets(7);
  withTriangles.jointTargets({0, 1.0, 0.002}, {}, targets);
  const auto params = *withTriangles.status(0).parameters;
  const double f = *gaits->frequencies.find(*withTriangles.status(0).configuration);
  EXPECT_DOUBLE_EQ(targets[0], TriangleOscillator(params, f).angleAt(1.0));
}

// A closed-loop program of one's own, without touching the core: it sees its joint angle.
class HoldTheAngleItFinds final : public ModuleProgram {
 public:
  void communicate(ModulePorts& ports, const ModuleClock&, const ModuleSensors& sensors) override {
    for (auto& p : ports) p.input.clear();
    seen_.push_back(sensors.jointAngleDeg);
  }
  double control(const ModuleClock& clock, const ModuleSensors& sensors) override {
    return clock.time < 0.5 ? 30.0 : sensors.jointAngleDeg;  // go to 30, then hold wherever it is
  }
  ModuleStatus status() const override { return {}; }
  static inline std::vector<double> seen_;
};

TEST(ModuleProgramSeam, AClosedLoopProgramSeesItsJointAngle) {
  const auto r = robot("kusanagi-2.xml");
  HoldTheAngleItFinds::seen_.clear();
  ModuleProgramSetup setup;
  setup.program = [](const ModuleProgramSetup&) { return std::make_unique<HoldTheAngleItFinds>(); };
  HormoneController controller(r, setup);
  MujocoSimulation sim(MujocoModel::build(r, {}));
  RunOptions options;
  options.duration = 1.0;
  runController(sim, controller, options);
  ASSERT_EQ(HoldTheAngleItFinds::seen_.size(), 2u * 10u);  // two modules, ten communication steps
  EXPECT_EQ(HoldTheAngleItFinds::seen_[0], 0.0);
  EXPECT_NEAR(HoldTheAngleItFinds::seen_.back(), 30.0, 3.0);  // it reached 30 and held
  for (double a : sim.jointAngles()) EXPECT_NEAR(a, 30.0, 3.0);
}

}  // namespace
}  // namespace hormodular

namespace hormodular {
namespace {

// Walker-6 is none of the thesis robots: evolved for the tree protocol (tools/regenerate-tree-gaits.sh),
// it walks with the hormone controller at 90 % or more of the same gait open-loop.
TEST(NewRobot, WalkerSixWalksWithHormonesAsFastAsOpenLoop) {
  const auto r = loadRobotFile(kSource / "robots/walker-6.xml").robot;
  const auto gaits = std::make_shared<GaitLibrary>(readGaitLibrary(kSource / "gaits/tree", {}, nullptr));
  const auto model = MujocoModel::build(r, {});
  RunOptions options;
  options.duration = 20;
  MujocoSimulation hormoneSim(model);
  HormoneController hormones(r, {Protocol::tree(), gaits});
  const double withHormones = *runController(hormoneSim, hormones, options).speed;
  MujocoSimulation openLoopSim(model);
  OpenLoopController openLoop(readGenotype(kSource / "gaits/tree/walker-6.genotype", r->moduleCount(), nullptr));
  const double openLoopSpeed = *runController(openLoopSim, openLoop, options).speed;
  EXPECT_GT(openLoopSpeed, 0.05);  // 5 cm/s: it walks
  EXPECT_GE(withHormones, 0.9 * openLoopSpeed);
  EXPECT_EQ(hormones.discoverySteps(), 4);
  // The thesis protocol cannot name it.
  EXPECT_FALSE(runProtocolDry(r, {Protocol::thesis(), nullptr}).configuration.has_value());
}

TEST(TreeIndexFiles, EveryLineWritesBackWholeHoweverLongItsNames) {
  // A robot name of 200 characters gives a table name as long; the index once cut rows at 160.
  const std::string name(200, 'r');
  const std::vector<TreeIndexLine> lines = {{0xd1bee0075212a031, 1.4820049945595353, name + ".txt", name, 3},
                                            {0x1, 0.5, "t.txt", "", 4}};
  const auto again = parseTreeIndex(formatTreeIndex(lines), "index.txt");
  ASSERT_EQ(again.size(), 2u);
  for (size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(again[i].signature, lines[i].signature);
    EXPECT_EQ(again[i].frequency, lines[i].frequency);
    EXPECT_EQ(again[i].table, lines[i].table);
    EXPECT_EQ(again[i].robot, lines[i].robot);
  }
  // Space around the robot's name is not part of it (a tab, a second carriage return).
  EXPECT_EQ(parseTreeIndex("0000000000000001 0.5 t.txt \v walker 6\t\r\r\n", "index.txt").at(0).robot, "walker 6");
}

}  // namespace
}  // namespace hormodular

namespace hormodular {
namespace {

// The live sensors at every control step: gravity in the module's own frame (the IMU), its angular
// rate and the joint's speed; a stateful control step that integrates them.
class RecordMotion final : public ModuleProgram {
 public:
  void communicate(ModulePorts& ports, const ModuleClock&, const ModuleSensors&) override {
    for (auto& p : ports) p.input.clear();
  }
  double control(const ModuleClock& clock, const ModuleSensors& sensors) override {
    if (samples_ == 0) first_ = sensors;
    ++samples_;
    live_ = live_ && sensors.imuLive;
    largestRate_ = std::max(
        largestRate_, std::hypot(sensors.angularRateDegS[0], sensors.angularRateDegS[1], sensors.angularRateDegS[2]));
    largestJointSpeed_ = std::max(largestJointSpeed_, std::abs(sensors.jointVelocityDegS));
    return clock.time < 0.3 ? 0.0 : 40.0;  // hold, then swing to 40 degrees
  }
  ModuleStatus status() const override { return {}; }
  ModuleSensors first_;
  long samples_ = 0;
  bool live_ = true;
  double largestRate_ = 0, largestJointSpeed_ = 0;
};

TEST(ModuleProgramSeam, LiveSensorsReadGravityInTheModulesFrameAndItsMotion) {
  const auto r = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  std::vector<RecordMotion*> programs;
  ModuleProgramSetup setup;
  setup.program = [&programs](const ModuleProgramSetup&) {
    auto p = std::make_unique<RecordMotion>();
    programs.push_back(p.get());
    return p;
  };
  HormoneController controller(r, setup);
  MujocoSimulation sim(MujocoModel::build(r, {}));
  RunOptions options;
  options.duration = 1.0;
  runController(sim, controller, options);
  ASSERT_EQ(programs.size(), 7u);
  for (int m = 0; m < 7; ++m) {
    const RecordMotion& p = *programs[static_cast<size_t>(m)];
    EXPECT_EQ(p.samples_, 200);
    EXPECT_TRUE(p.live_);
    // At rest, gravity in the module frame is the world's -Z turned by the module's orientation.
    const Rotation rotation = r->module(m).orientation.rotation();
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(p.first_.gravity[static_cast<size_t>(k)], -rotation.m[2][static_cast<size_t>(k)], 0.05)
          << "module " << m << " axis " << k;
    EXPECT_GT(p.largestJointSpeed_, 50.0) << "the joint swung: degrees per second";
    EXPECT_GT(p.largestRate_, 1.0) << "the swing moved the module";
  }
  // With --imu-noise the readings turn by up to that much.
  options.imu.noiseDeg = 20;
  programs.clear();
  HormoneController noisy(r, setup);
  MujocoSimulation again(MujocoModel::build(r, {}));
  runController(again, noisy, options);
  for (int m = 0; m < 7; ++m) {
    const auto& g = programs[static_cast<size_t>(m)]->first_.gravity;
    const Rotation rotation = r->module(m).orientation.rotation();
    double dot = 0;
    for (size_t k = 0; k < 3; ++k) dot -= g[k] * rotation.m[2][k];
    const double angle = std::acos(std::clamp(dot, -1.0, 1.0)) * 180 / std::numbers::pi;
    EXPECT_LE(angle, 20.0 + 1.0) << "module " << m;
    EXPECT_GT(angle, 0.01) << "module " << m;
  }
}

}  // namespace
}  // namespace hormodular
