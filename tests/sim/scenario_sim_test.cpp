// SPDX-License-Identifier: GPL-3.0-or-later
// Scenarios in the physics: the tripod that loses its tail limb at t = 10 s re-discovers and walks
// on its two-limb gait; a module moved elsewhere is bolted where the event says and found there;
// failed joints; the same seed gives the same bits. And the CLI's report of it.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "error_text.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/sim/scenario_run.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "hormodular/topology/wiring.hpp"
#include "hormones/tree_program.hpp"
#include "required_tools.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

struct ScenarioSetup {
  RobotPtr robot = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  std::shared_ptr<GaitLibrary> gaits = std::make_shared<GaitLibrary>();
  Scenario scenario;
  MujocoModelPtr model;

  explicit ScenarioSetup(const std::string& events, const SimulationSettings& settings = {}) {
    Diagnostics notes;
    *gaits = readGaitLibrary(kSource / "gaits/tree", {}, &notes);
    mergeGaitLibrary(*gaits, readGaitLibrary(kSource / "gaits/reconfiguration", {}, &notes), "reconfiguration");
    scenario = parseScenario(events, "test scenario", *robot);
    model = MujocoModel::build(robot, settings, initialContactCapacity(*robot), std::nullopt,
                               scenarioBolts(scenario, *robot));
  }
  RunOptions options(double seconds) const {
    RunOptions o;
    o.duration = seconds;
    return o;
  }
};

// How far body2 of bolt k is from where the weld holds it (m).
double boltGap(const MujocoSimulation& sim, size_t bolt) {
  const mjModel* m = sim.model().model();
  const mjData* d = sim.data();
  const int eq = sim.model().boltEqualities().at(bolt);
  const int b1 = m->eq_obj1id[eq], b2 = m->eq_obj2id[eq];
  mjtNum target[3], quat[4];
  mju_mulPose(target, quat, d->xpos + 3 * b1, d->xquat + 4 * b1, m->eq_data + mjNEQDATA * eq + 3,
              m->eq_data + mjNEQDATA * eq + 6);
  return std::hypot(target[0] - d->xpos[3 * b2], target[1] - d->xpos[3 * b2 + 1], target[2] - d->xpos[3 * b2 + 2]);
}

double distanceBetween(const MujocoSimulation& sim, int a, int b) {
  const auto poses = sim.modulePoses();
  const auto& p = poses.at(static_cast<size_t>(a)).position;
  const auto& q = poses.at(static_cast<size_t>(b)).position;
  return std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
}

TEST(ScenarioPhysics, TheTripodThatLosesItsTailRediscoversAndWalksOnItsTwoLimbGait) {
  ScenarioSetup setup("10 detach 0 back\n");
  MujocoSimulation sim(setup.model);
  HormoneController controller(setup.robot, ModuleProgramSetup{Protocol::tree(), setup.gaits});
  const auto noTail = runProtocolDry(loadRobotFile(kSource / "robots/multidof-7-tripod-no-tail.xml").robot,
                                     ModuleProgramSetup{Protocol::tree(), nullptr});
  const ScenarioOutcome outcome = runScenario(sim, controller, setup.scenario, setup.options(30), setup.gaits.get());
  ASSERT_EQ(outcome.events.size(), 1u);
  const EventReport& e = outcome.events[0];
  EXPECT_EQ(e.step, 100);
  ASSERT_TRUE(e.noticedStep.has_value());
  EXPECT_LE(*e.noticedStep - e.step, kLinkTimeoutSteps + 1);
  ASSERT_TRUE(e.rediscoveredStep.has_value());
  EXPECT_LE(*e.rediscoveredStep - *e.noticedStep, 2 * 2 + 1);  // 2·radius + 1: the remaining robot has radius 2
  EXPECT_EQ(e.configuration, noTail.configuration);
  EXPECT_TRUE(e.configurationHasGait);
  EXPECT_GT(e.speedBeforeCmS, 5.0);
  EXPECT_GT(e.speedAfterCmS, 1.0) << "it walks on its two-limb gait";
  // Every module of the body runs its two-limb parameters.
  for (int m : {0, 2, 3, 5, 6}) {
    EXPECT_EQ(controller.status(static_cast<size_t>(m)).configuration, noTail.configuration) << m;
    EXPECT_TRUE(controller.status(static_cast<size_t>(m)).parameters.has_value()) << m;
  }
  for (int m : {0, 2, 3, 5, 6}) EXPECT_EQ(controller.status(static_cast<size_t>(m)).gait, GaitOrigin::Table) << m;
  // The lost limb has no table: it runs the default gait its two modules derive.
  for (int m : {1, 4}) EXPECT_EQ(controller.status(static_cast<size_t>(m)).gait, GaitOrigin::Default) << m;
  // The limb is a separate body: the robot walked away from it.
  EXPECT_GT(distanceBetween(sim, 0, 1), 0.3);
}

TEST(ScenarioPhysics, WeldsHoldTheMatedPoseUntilTheEvent) {
  ScenarioSetup setup("10 detach 0 back\n");
  MujocoSimulation sim(setup.model);
  EXPECT_LT(boltGap(sim, 0), 1e-9) << "the weld's pose is the mated pose";
  HormoneController controller(setup.robot, ModuleProgramSetup{Protocol::tree(), setup.gaits});
  runScenario(sim, controller, setup.scenario, setup.options(8), setup.gaits.get());
  EXPECT_LT(boltGap(sim, 0), 0.003) << "walking, the bolt stays shut";
}

TEST(ScenarioPhysics, AModuleMovedElsewhereIsBoltedThereAndFoundInItsNewPlace) {
  ScenarioSetup setup("2 detach 1 front\n4 attach 5 front 4 back 0\n");
  MujocoSimulation sim(setup.model);
  // The module taken off holds still (no default gait) so that it goes on where the test puts it.
  ModuleProgramSetup program{Protocol::tree(), setup.gaits};
  program.defaultGait = false;
  HormoneController controller(setup.robot, program);
  const auto outcome = runScenario(sim, controller, setup.scenario, setup.options(8), setup.gaits.get());
  ASSERT_EQ(outcome.events.size(), 2u);
  EXPECT_TRUE(outcome.events[1].noticedStep.has_value());
  EXPECT_TRUE(outcome.events[1].rediscoveredStep.has_value());
  EXPECT_EQ(controller.status(4).configuration, controller.status(0).configuration);
  EXPECT_EQ(controller.status(4).role, ModuleRole::Leg);
  EXPECT_LT(boltGap(sim, 1), 0.003) << "module 4 sits on module 5's front";
  EXPECT_LT(distanceBetween(sim, 4, 5), 0.12);
}

TEST(ScenarioPhysics, ALimbBoltedBackWithAnotherRotationGetsABoltOfItsOwn) {
  ScenarioSetup setup("2 detach 0 back\n4 attach 0 back 1 back 3\n6 detach 0 back\n7 attach 0 back 1 back 1\n");
  ASSERT_EQ(setup.model->bolts().size(), 2u);  // the file's bolt (rotation 1) is reused at 7 s
  EXPECT_EQ(setup.model->bolts()[1].rotation, 3);
  // Without the two-limb gait the body holds still while the limb is off, so the limb goes back
  // clear of the floor (on the rocking two-limb walker it would go 5 cm into it: refused).
  Diagnostics notes;
  const auto treeGaits = std::make_shared<GaitLibrary>(readGaitLibrary(kSource / "gaits/tree", {}, &notes));
  MujocoSimulation sim(setup.model);
  ModuleProgramSetup program{Protocol::tree(), treeGaits};
  program.defaultGait = false;
  HormoneController controller(setup.robot, program);
  runScenario(sim, controller, setup.scenario, setup.options(5), treeGaits.get());
  EXPECT_LT(boltGap(sim, 1), 0.003);
  MujocoSimulation again(setup.model);
  HormoneController fresh(setup.robot, program);
  runScenario(again, fresh, setup.scenario, setup.options(9), treeGaits.get());
  EXPECT_LT(boltGap(again, 0), 0.003);
  EXPECT_EQ(fresh.status(1).configuration, fresh.status(0).configuration);
}

TEST(ScenarioPhysics, AFrozenJointHoldsItsAngleAndTheRunIsDeterministic) {
  ScenarioSetup setup("3 fail 2 freeze\n3 loss 0 left 0.5\n");
  const auto runFor = [&](double seconds, std::vector<double>* angles) {
    MujocoSimulation sim(setup.model);
    HormoneController controller(setup.robot, ModuleProgramSetup{Protocol::tree(), setup.gaits});
    const auto outcome = runScenario(sim, controller, setup.scenario, setup.options(seconds), setup.gaits.get());
    *angles = sim.jointAngles();
    return outcome;
  };
  std::vector<double> first, second, earlier;
  const auto a = runFor(6, &first);
  const auto b = runFor(6, &second);
  runFor(4, &earlier);
  EXPECT_EQ(first, second);
  EXPECT_EQ(a.result.distance, b.result.distance);
  EXPECT_NEAR(first[2], earlier[2], 2.0) << "the frozen joint holds its angle";
  EXPECT_GT(std::abs(first[0] - earlier[0]) + std::abs(first[5] - earlier[5]), 0.0);
  ASSERT_EQ(a.events.size(), 2u);
  EXPECT_TRUE(a.events[0].noticedStep.has_value()) << "its neighbours stop hearing it";
}

TEST(ScenarioPhysics, ALimpJointAppliesNoTorque) {
  ScenarioSetup setup("1 fail 3 limp\n");
  MujocoSimulation sim(setup.model);
  HormoneController controller(setup.robot, ModuleProgramSetup{Protocol::tree(), setup.gaits});
  runScenario(sim, controller, setup.scenario, setup.options(3), setup.gaits.get());
  EXPECT_EQ(sim.jointTorques().at(3), 0.0);
  EXPECT_TRUE(controller.failed(3));
}

TEST(ScenarioPhysics, ModuleProgramsOnThreadsGiveTheSameBits) {
  ScenarioSetup setup("4 detach 0 back\n");
  const auto runWith = [&](bool threads, std::vector<double>* angles) {
    MujocoSimulation sim(setup.model);
    TransportSettings transport;
    transport.threads = threads;
    HormoneController controller(setup.robot, ModuleProgramSetup{Protocol::tree(), setup.gaits}, transport);
    const auto outcome = runScenario(sim, controller, setup.scenario, setup.options(8), setup.gaits.get());
    *angles = sim.jointAngles();
    return std::pair{outcome, controller.statuses()};
  };
  std::vector<double> one, many;
  const auto [sequential, sequentialStatus] = runWith(false, &one);
  const auto [threaded, threadedStatus] = runWith(true, &many);
  EXPECT_EQ(one, many);
  EXPECT_EQ(sequential.result.distance, threaded.result.distance);
  EXPECT_EQ(sequential.events[0].rediscoveredStep, threaded.events[0].rediscoveredStep);
  for (size_t m = 0; m < sequentialStatus.size(); ++m) EXPECT_EQ(sequentialStatus[m].key, threadedStatus[m].key) << m;
}

// Random scenarios on the tripod in the physics: nothing crashes or goes unstable, and at the end
// no working module runs parameters of a configuration its part does not have.
TEST(ScenarioPhysics, RandomScenariosNeverCrashNorLeaveStaleParameters) {
  const auto tripod = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  int scenarios = 0, refused = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    PortableRandom random(seed);
    Wiring plan(*tripod);
    std::vector<int> loose;  // roots of the parts detached so far (the far side of their detach)
    std::vector<bool> failed(7, false);
    std::string text;
    double t = 0.5;
    for (int e = 0; e < 5; ++e) {
      t += 0.6 + 0.1 * random.below(10);
      const int m = random.below(7);
      const int kind = random.below(5);
      std::vector<Connector> used, free;
      for (Connector c : kAllConnectors) (plan.at(m, c) ? used : free).push_back(c);
      const auto pick = [&](const std::vector<Connector>& list) {
        return list[static_cast<size_t>(random.below(static_cast<int>(list.size())))];
      };
      const std::string at = std::to_string(t) + " ";
      if (kind == 0 && !used.empty()) {
        const Connector c = pick(used);
        const int other = plan.detach(m, c).module;
        const auto side = plan.partOf(m);
        const bool mStays = std::any_of(side.begin(), side.end(), [&](int k) {
          return k == kinematicRoot(*tripod) || std::find(loose.begin(), loose.end(), k) != loose.end();
        });
        loose.push_back(mStays ? other : m);
        text += at + "detach " + std::to_string(m) + " " + std::string(name(c)) + "\n";
      } else if (kind == 1 && !loose.empty() && !free.empty()) {
        const int root = loose.back();
        const auto part = plan.partOf(root);
        std::vector<Connector> rootFree;
        for (Connector c : kAllConnectors)
          if (!plan.at(root, c)) rootFree.push_back(c);
        if (std::find(part.begin(), part.end(), m) != part.end() || rootFree.empty()) continue;
        const Connector mc = pick(free), rc = pick(rootFree);
        const int rotation = random.below(4);
        plan.attach(m, mc, root, rc, rotation);
        loose.pop_back();
        text += at + "attach " + std::to_string(m) + " " + std::string(name(mc)) + " " + std::to_string(root) + " " +
                std::string(name(rc)) + " " + std::to_string(rotation) + "\n";
      } else if (kind == 2 && !failed[static_cast<size_t>(m)]) {
        failed[static_cast<size_t>(m)] = true;
        text += at + "fail " + std::to_string(m) + (random.below(2) ? " limp\n" : " freeze\n");
      } else if (kind == 3) {
        text += at + "loss " + std::to_string(m) + " front 0.3\n";
      } else if (kind == 4) {
        text += at + "clock " + std::to_string(m) + " 2000\n";
      }
    }
    SCOPED_TRACE("seed " + std::to_string(seed) + ":\n" + text);
    ScenarioSetup setup(text);
    MujocoSimulation sim(setup.model);
    TransportSettings transport;
    transport.forceConcurrent = setup.scenario.changesClocks();
    HormoneController controller(setup.robot, ModuleProgramSetup{Protocol::tree(), setup.gaits}, transport);
    // A placement inside the floor or the robot is refused (naming its line); the rest must run.
    try {
      runScenario(sim, controller, setup.scenario, setup.options(t + 3), setup.gaits.get());
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("this attach would put module"), std::string::npos) << e.what();
      ++refused;
      continue;
    }
    for (size_t m = 0; m < 7; ++m) {
      if (controller.failed(m)) continue;
      const ModuleStatus s = controller.status(m);
      if (!s.parameters) continue;
      ASSERT_TRUE(s.configuration && s.key);
      // A table's gait for a configuration the folders have, the default gait for one they lack.
      if (s.gait == GaitOrigin::Table)
        EXPECT_TRUE(setup.gaits->find(*s.configuration, *s.key).has_value()) << "module " << m;
      else
        EXPECT_FALSE(setup.gaits->tables.count(*s.configuration)) << "module " << m;
      // The configuration it runs is the one its part has now: every working module it can talk
      // to (bolted through working modules: a failed one cuts the part in two) agrees.
      std::vector<int> talking{static_cast<int>(m)};
      std::vector<bool> seen(7, false);
      seen[m] = true;
      for (size_t next = 0; next < talking.size(); ++next)
        for (Connector c : kAllConnectors)
          if (const auto& link = controller.wiring().at(talking[next], c);
              link && !seen[static_cast<size_t>(link->module)] &&
              !controller.failed(static_cast<size_t>(link->module))) {
            seen[static_cast<size_t>(link->module)] = true;
            talking.push_back(link->module);
          }
      for (int other : talking)
        EXPECT_EQ(controller.status(static_cast<size_t>(other)).configuration, s.configuration) << m << " vs " << other;
    }
    ++scenarios;
  }
  EXPECT_EQ(scenarios + refused, 8);
  EXPECT_GE(scenarios, 4) << "most random scenarios run to the end";
}

// An attach that would put the part inside the floor is refused with the event's line, before
// anything moves; MuJoCo would otherwise push it out and fling the robot (reported as walking).
TEST(ScenarioPhysics, APlacementInsideTheFloorIsRefusedAndNothingMoves) {
  // The tail limb bolted on the front without its quarter turn: its bent joint points into the floor.
  ScenarioSetup setup("1 detach 0 back\n1.5 attach 0 front 1 back 0\n");
  MujocoSimulation sim(setup.model);
  HormoneController controller(setup.robot, ModuleProgramSetup{Protocol::tree(), setup.gaits});
  const std::string error =
      testing::errorOf([&] { runScenario(sim, controller, setup.scenario, setup.options(2), setup.gaits.get()); });
  EXPECT_NE(error.find("test scenario:2: at t = 1.5 s this attach would put module"), std::string::npos) << error;
  EXPECT_NE(error.find("inside the floor"), std::string::npos) << error;
  EXPECT_GT(boltGap(sim, 1), 0.05) << "the limb was not moved there";
}

// On a terrain the ground is the height field (or the steps), not a plane: a placement inside it
// is refused the same way.
TEST(ScenarioPhysics, APlacementInsideATerrainIsRefused) {
  const auto plateau = std::filesystem::temp_directory_path() / ("plateau-" + std::to_string(getpid()) + ".csv");
  std::ofstream(plateau) << "1,1\n1,1\n";
  for (const std::string& spec : {"heightmap:" + plateau.string() + ":20:20:0.3", std::string("steps:0.02:0.1")}) {
    SimulationSettings settings;
    settings.terrain = parseTerrain(spec);
    ScenarioSetup setup("1 detach 0 back\n1.5 attach 0 front 1 back 0\n", settings);
    MujocoSimulation sim(setup.model);
    HormoneController controller(setup.robot, ModuleProgramSetup{Protocol::tree(), setup.gaits});
    const std::string error =
        testing::errorOf([&] { runScenario(sim, controller, setup.scenario, setup.options(2), setup.gaits.get()); });
    EXPECT_NE(error.find("inside the floor"), std::string::npos) << spec << ": " << error;
  }
  std::filesystem::remove(plateau);
}

// A placement never moves the part that holds the robot's centre: the distance would count the jump.
TEST(ScenarioPhysics, APlacementNeverMovesThePartThatHoldsTheCentre) {
  ScenarioSetup setup("1 detach 0 back\n2 attach 0 back 1 back 1\n");
  MujocoSimulation sim(setup.model);
  sim.setBolted(0, false);
  const auto centre = sim.centre();
  EXPECT_NE(testing::errorOf([&] {
              sim.placeAndBolt(0, {0, 2, 3, 5, 6});
            }).find("cannot move module 0: its part holds the robot's centre"),
            std::string::npos);
  EXPECT_EQ(sim.centre(), centre);
  EXPECT_EQ(sim.distanceTravelled(), 0.0);
}

// The overlap a placement may have is far deeper than what a robot at rest sinks into the floor
// (soft contacts): a part put where a resting box would be is never refused for it.
TEST(ScenarioPhysics, ARobotAtRestSinksFarLessThanThePlacementLimit) {
  ScenarioSetup setup("");
  MujocoSimulation sim(setup.model);
  HormoneController controller(setup.robot, ModuleProgramSetup{Protocol::tree(), nullptr});  // no gait: it holds still
  ControlLoop loop(sim, controller, setup.options(2));
  double deepest = 0;
  while (!loop.done()) {
    loop.step();
    if (sim.time() < 1) continue;  // settled
    for (int i = 0; i < sim.data()->ncon; ++i) deepest = std::max(deepest, -sim.data()->contact[i].dist);
  }
  EXPECT_GT(deepest, 0.0) << "it rests on the floor";
  EXPECT_LT(deepest, kPlacementOverlapLimit / 10) << "deepest contact " << deepest << " m";
}

TEST(ScenarioCli, JsonListsTheEvents) {
  const auto r =
      testing::runCli("simulate " + (kSource / "robots/multidof-7-tripod.xml").string() + " --gaits " +
                      (kSource / "gaits/tree").string() + " --gaits " + (kSource / "gaits/reconfiguration").string() +
                      " --scenario " + (kSource / "scenarios/tripod-loses-tail.txt").string() + " --time 14 --json");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["events"].size(), 1u);
  const auto& e = j["events"][0];
  for (const char* field :
       {"time", "kind", "noticed_step", "rediscovered_step", "configuration", "speed_before_cm_s", "speed_after_cm_s"})
    EXPECT_TRUE(e.contains(field)) << field;
  EXPECT_EQ(e["kind"], "detach");
  EXPECT_EQ(e["configuration_name"], "MultiDof-7-tripod-no-tail");
}

TEST(ScenarioCli, RenderShowsTheScenario) {
  testing::TempDir dir;
  const auto frames = dir.path() / "frames";
  const auto r = testing::runCli("render " + (kSource / "robots/multidof-7-tripod.xml").string() + " --gaits " +
                                 (kSource / "gaits/tree").string() + " --scenario " +
                                 (kSource / "scenarios/tripod-loses-tail.txt").string() +
                                 " --time 12 --fps 2 --size 64x48 -o " + frames.string());
  if (r.out.find("no offscreen OpenGL") != std::string::npos) SKIP_UNLESS_REQUIRED(r.out);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("(25 frames"), std::string::npos) << r.out;
  // The same run without the scenario, twice: those two give the same last frame (the render is
  // deterministic), the scenario's differs (the tail limb came off).
  std::vector<std::vector<std::filesystem::path>> plainFrames;
  for (const char* name : {"plain-1", "plain-2"}) {
    const auto p = testing::runCli("render " + (kSource / "robots/multidof-7-tripod.xml").string() + " --gaits " +
                                   (kSource / "gaits/tree").string() + " --time 12 --fps 2 --size 64x48 -o " +
                                   (dir.path() / name).string());
    ASSERT_EQ(p.exitCode, 0) << p.out;
    plainFrames.emplace_back();
    for (const auto& e : std::filesystem::directory_iterator(dir.path() / name)) plainFrames.back().push_back(e.path());
    std::sort(plainFrames.back().begin(), plainFrames.back().end());
  }
  std::vector<std::filesystem::path> with;
  for (const auto& e : std::filesystem::directory_iterator(frames)) with.push_back(e.path());
  std::sort(with.begin(), with.end());
  const auto& without = plainFrames[0];
  ASSERT_EQ(with.size(), without.size());
  ASSERT_GE(with.size(), 25u);
  const auto bytes = [](const std::filesystem::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(bytes(plainFrames[1][24]), bytes(without[24])) << "the same run renders the same frame";
  EXPECT_NE(bytes(with[24]), bytes(without[24])) << "12 s: the scenario shows";
}

TEST(ScenarioCli, ThesisProtocolAndBadFilesAreRefused) {
  const std::string tripod = (kSource / "robots/multidof-7-tripod.xml").string();
  const auto thesis = testing::runCli("simulate " + tripod + " --gaits " + (kSource / "gaits/thesis").string() +
                                      " --scenario " + (kSource / "scenarios/tripod-loses-tail.txt").string());
  EXPECT_EQ(thesis.exitCode, 1);
  EXPECT_NE(thesis.out.find("--scenario: the thesis protocol does not follow a robot that changes"), std::string::npos)
      << thesis.out;
  const auto openLoop = testing::runCli("simulate " + (kSource / "robots/kusanagi-2.xml").string() +
                                        " --open-loop --params " + (kSource / "gaits/kusanagi-2.genotype").string() +
                                        " --scenario " + (kSource / "scenarios/tripod-loses-tail.txt").string());
  EXPECT_EQ(openLoop.exitCode, 1);
  EXPECT_NE(openLoop.out.find("--scenario applies to the hormone controller"), std::string::npos) << openLoop.out;
  testing::TempDir dir;
  const auto bad = dir.path() / "bad.txt";
  std::ofstream(bad) << "# fine\n5 detach 0 front\n";
  const auto r = testing::runCli("simulate " + tripod + " --gaits " + (kSource / "gaits/tree").string() +
                                 " --scenario " + bad.string());
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find(bad.string() + ":2: cannot detach module 0 front"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace hormodular
