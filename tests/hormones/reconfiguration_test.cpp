// SPDX-License-Identifier: GPL-3.0-or-later
// Robots that change while they run and modules that do not run in lock step: the scenario file,
// the controller's reaction to events (no physics), the concurrent transport and the thread mode.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <queue>
#include <set>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/robot/scenario.hpp"
#include "hormodular/sim/scenario_run.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "hormodular/topology/wiring.hpp"
#include "hormones/threaded_run.hpp"
#include "hormones/tree_program.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;
RobotPtr shipped(const std::string& file) {
  return loadRobotFile(kSource / "robots" / file).robot;
}

std::string parseError(const std::string& text, const RobotDescription& robot) {
  try {
    parseScenario(text, "s.txt", robot);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioFile, ReadsEveryEventCommentsAndBlankLines) {
  const auto tripod = shipped("multidof-7-tripod.xml");
  const Scenario s = parseScenario(
      "# a comment\n\n12 attach 0 back 1 back 1  # bolt it back on\n10 detach 0 back\n"
      "1 fail 5 freeze\n2 loss 2 front 0.25\n3 clock 6 -250\n4 fail 6 limp\n",
      "s.txt", *tripod);
  ASSERT_EQ(s.events.size(), 6u);
  EXPECT_EQ(s.events[0].kind, ScenarioEventKind::Fail);  // sorted by time
  EXPECT_EQ(s.events[0].failure, FailureMode::Freeze);
  EXPECT_EQ(s.events[1].kind, ScenarioEventKind::Loss);
  EXPECT_DOUBLE_EQ(s.events[1].fraction, 0.25);
  EXPECT_EQ(s.events[2].kind, ScenarioEventKind::Clock);
  EXPECT_DOUBLE_EQ(s.events[2].ppm, -250);
  EXPECT_EQ(s.events[3].failure, FailureMode::Limp);
  EXPECT_EQ(s.events[4].kind, ScenarioEventKind::Detach);
  EXPECT_EQ(s.events[4].line, 4);
  EXPECT_EQ(s.events[5].kind, ScenarioEventKind::Attach);
  EXPECT_EQ(s.events[5].other, 1);
  EXPECT_EQ(s.events[5].rotation, 1);
  EXPECT_EQ(s.events[5].text, "12 attach 0 back 1 back 1");
  EXPECT_TRUE(s.changesWiring());
  EXPECT_TRUE(s.changesClocks());
}

TEST(ScenarioFile, NamesTheLineOfEveryMistake) {
  const auto tripod = shipped("multidof-7-tripod.xml");
  const std::pair<const char*, const char*> cases[] = {
      {"1 explode 0\n", "s.txt:1: \"explode\" is not an event"},
      {"\n nan detach 0 back\n", "s.txt:2: event time: nan"},
      {"-1 detach 0 back\n", "s.txt:1: event time: -1 is out of range"},
      {"1 detach 9 back\n", "s.txt:1: module: 9 is out of range"},
      {"1 detach 0 top\n", "s.txt:1: \"top\" is not a connector"},
      {"1 detach 0 front\n", "s.txt:1: cannot detach module 0 front: nothing is bolted there"},
      {"1 detach 0 back\n2 detach 0 back\n", "s.txt:2: cannot detach module 0 back"},
      {"1 detach 0\n", "s.txt:1: `detach` takes 2 values after the time, got 1"},
      {"1 attach 0 front 4 front 1\n", "s.txt:1: cannot attach module 4 to module 0: they are already in one part"},
      {"1 detach 0 back\n2 attach 0 right 1 back 0\n",
       "s.txt:2: cannot attach to module 0 right: it is bolted to module 2"},
      {"1 detach 0 back\n2 attach 0 back 1 back 4\n", "s.txt:2: mating rotation: 4 is out of range"},
      {"1 fail 0 melt\n", "s.txt:1: \"melt\": a failing joint goes `limp` or `freeze`s"},
      {"1 fail 0 limp\n2 fail 0 freeze\n", "s.txt:2: module 0 has already failed"},
      {"1 loss 0 back 1.5\n", "s.txt:1: fraction of hormones lost: 1.5 is out of range"},
      {"1 clock 0 1e300\n", "s.txt:1: clock drift: 1e300 is out of range"},
      {"1 clock 0 inf\n", "s.txt:1: clock drift: inf"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string error = parseError(text, *tripod);
    EXPECT_NE(error.find(expected), std::string::npos) << text << " gave: " << error;
  }
}

// An attach moves module N's whole part: N must be the root of a part detached earlier (the module
// on the far side of its detach, from the part that keeps the centre or the old part's root).
TEST(ScenarioFile, AttachTakesTheRootOfAPartDetachedEarlier) {
  const auto tripod = shipped("multidof-7-tripod.xml");  // its centre module is 0
  const std::pair<const char*, const char*> refused[] = {
      {"1 detach 0 back\n2 attach 0 front 4 front 0\n",
       "s.txt:2: cannot attach module 4: it is not the root of its part (module 1, detached on line 1)"},
      {"1 detach 0 back\n2 attach 1 right 0 front 0\n",
       "s.txt:2: cannot attach module 0: its part holds the robot's centre"},
      {"1 detach 1 back\n2 attach 4 right 2 right 0\n",
       "s.txt:2: cannot attach module 2: its part holds the robot's centre"},
      // Bolted onto another detached part, it is no part's root any more.
      {"1 detach 0 back\n2 detach 2 front\n3 attach 5 front 1 back 0\n4 attach 0 back 1 right 0\n",
       "s.txt:4: cannot attach module 1: it is not the root of its part (module 5, detached on line 2)"},
  };
  for (const auto& [text, expected] : refused) {
    const std::string error = parseError(text, *tripod);
    EXPECT_NE(error.find(expected), std::string::npos) << text << " gave: " << error;
  }
  for (const char* text : {
           "1 detach 0 back\n2 detach 1 front\n3 attach 0 back 4 back 0\n",  // cut off the detached limb: its own root
           "1 detach 0 back\n2 detach 4 back\n3 attach 0 back 4 back 1\n",   // the far side from the old root
           "1 detach 0 back\n2 detach 1 front\n3 attach 0 back 1 back 1\n",  // the old root stays the root
           "1 detach 1 back\n2 attach 0 back 1 back 1\n",                    // detached from its own side
       })
    EXPECT_EQ(parseError(text, *tripod), "") << text;
}

TEST(Wiring, AttachTurnsThePartToTheOrientationTheBoltGives) {
  const auto tripod = shipped("multidof-7-tripod.xml");
  Wiring wiring(*tripod);
  const Connection gone = wiring.detach(0, Connector::Back);
  EXPECT_EQ(gone.module, 1);
  EXPECT_EQ(wiring.partOf(1), (std::vector<int>{1, 4}));
  // Bolted back as it was: the orientations the robot file gives.
  wiring.attach(0, Connector::Back, 1, Connector::Back, tripod->module(0).at(Connector::Back)->rotation);
  for (int m = 0; m < tripod->moduleCount(); ++m) EXPECT_EQ(wiring.orientation(m), tripod->module(m).orientation) << m;
  EXPECT_EQ(wiring.at(1, Connector::Back)->rotation, tripod->module(1).at(Connector::Back)->rotation);
}

// The controller alone, one communication step at a time, with events between steps.
struct DryRun {
  HormoneController controller;
  long step = 0;
  DryRun(const RobotPtr& robot, std::shared_ptr<const GaitLibrary> gaits = nullptr, TransportSettings transport = {},
         bool defaultGait = true)
      : controller(robot, setupOf(std::move(gaits), defaultGait), transport) {}
  static ModuleProgramSetup setupOf(std::shared_ptr<const GaitLibrary> gaits, bool defaultGait) {
    ModuleProgramSetup setup{Protocol::tree(), std::move(gaits)};
    setup.defaultGait = defaultGait;
    return setup;
  }
  void run(long steps) {
    for (long end = step + steps; step < end; ++step) {
      if (controller.concurrent()) {
        controller.advanceTo(static_cast<double>(step) * controller.transport().commPeriod, RobotSensors{});
      } else {
        controller.communicate(step, ControlTick{}, RobotSensors{});
        controller.deliver(step);
      }
    }
  }
};

// A robot made of the modules `part` of `robot` as wired now, with the orientations the wiring
// gives: what a fresh discovery of that part finds.
RobotPtr partAsRobot(const Wiring& wiring, const std::vector<int>& part) {
  RobotDraft draft;
  draft.name = "part";
  draft.sourceFile = "part";
  std::vector<int> indexOf(static_cast<size_t>(wiring.moduleCount()), -1);
  for (size_t i = 0; i < part.size(); ++i) indexOf[static_cast<size_t>(part[i])] = static_cast<int>(i);
  for (size_t i = 0; i < part.size(); ++i) {
    RobotDraft::DraftModule m;
    m.index = static_cast<int>(i);
    m.orientation = wiring.orientation(part[i]);
    for (Connector c : kAllConnectors)
      if (const auto& link = wiring.at(part[i], c))
        m.connections.push_back({c, indexOf[static_cast<size_t>(link->module)], link->remote, std::nullopt, 0});
    draft.modules.push_back(m);
  }
  return RobotDescription::validate(draft);
}

// Every working module holds the configuration and key a fresh discovery of its part gives.
void expectEveryPartRediscovered(const HormoneController& controller, const std::string& context) {
  const Wiring& wiring = controller.wiring();
  std::set<int> done;
  for (int m = 0; m < wiring.moduleCount(); ++m) {
    if (done.count(m)) continue;
    std::vector<int> part;
    for (int member : wiring.partOf(m)) {
      done.insert(member);
      if (!controller.failed(static_cast<size_t>(member))) part.push_back(member);
    }
    // A failed module splits its part: its neighbours hear nothing from it.
    Wiring alive = wiring;
    for (int member : wiring.partOf(m))
      if (controller.failed(static_cast<size_t>(member)))
        for (Connector c : kAllConnectors)
          if (alive.at(member, c)) alive.detach(member, c);
    std::set<int> checked;
    for (int member : part) {
      if (checked.count(member)) continue;
      const auto piece = alive.partOf(member);
      const ProtocolOutcome fresh =
          runProtocolDry(partAsRobot(alive, piece), ModuleProgramSetup{Protocol::tree(), nullptr});
      for (size_t i = 0; i < piece.size(); ++i) {
        checked.insert(piece[i]);
        const ModuleStatus s = controller.status(static_cast<size_t>(piece[i]));
        EXPECT_EQ(s.configuration, fresh.configuration) << context << ", module " << piece[i];
        EXPECT_EQ(s.key, fresh.modules[i].key) << context << ", module " << piece[i];
      }
    }
  }
}

TEST(Reconfiguration, ADetachedLimbIsNoticedWithinTheTimeoutAndBothPartsRediscover) {
  const auto tripod = shipped("multidof-7-tripod.xml");
  DryRun run(tripod);
  run.run(20);
  const auto before = run.controller.statuses();
  run.controller.detach(0, Connector::Back);
  const long event = run.step;
  long noticed = -1;
  while (noticed < 0 && run.step < event + 50) {
    run.run(1);
    if (run.controller.status(0).localId != before[0].localId) noticed = run.step - 1;
  }
  ASSERT_GE(noticed, 0);
  EXPECT_LE(noticed - event, kLinkTimeoutSteps + 1);
  run.run(20);
  expectEveryPartRediscovered(run.controller, "tripod without its tail");
  EXPECT_NE(run.controller.status(0).configuration, before[0].configuration);
  EXPECT_NE(run.controller.status(1).configuration, run.controller.status(0).configuration);
}

TEST(Reconfiguration, AModuleAttachedElsewhereIsFoundInItsNewPlace) {
  const auto tripod = shipped("multidof-7-tripod.xml");
  DryRun run(tripod);
  run.run(20);
  const auto tailKey = run.controller.status(4).key;
  run.controller.detach(1, Connector::Front);  // module 4, the tail's tip, comes off
  run.run(20);
  run.controller.attach(5, Connector::Front, 4, Connector::Back, 0);  // and goes on the right limb's tip
  run.run(30);
  expectEveryPartRediscovered(run.controller, "tail tip moved to the right limb");
  EXPECT_EQ(run.controller.status(4).configuration, run.controller.status(0).configuration);
  EXPECT_NE(run.controller.status(4).key, tailKey);
}

TEST(Reconfiguration, WithoutAGaitForTheNewShapeTheModulesRunTheDefaultGaitOrHoldStill) {
  const auto tripod = shipped("multidof-7-tripod.xml");
  Diagnostics notes;
  auto gaits = std::make_shared<GaitLibrary>(readGaitLibrary(kSource / "gaits" / "tree", {}, &notes));
  for (bool defaultGait : {true, false}) {
    DryRun run(tripod, gaits, {}, defaultGait);
    run.run(20);
    for (size_t m = 0; m < 7; ++m) {
      ASSERT_TRUE(run.controller.status(m).parameters.has_value()) << m;
      ASSERT_EQ(run.controller.status(m).gait, GaitOrigin::Table) << m;
    }
    run.controller.detach(0, Connector::Back);
    run.run(30);
    for (size_t m = 0; m < 7; ++m) {
      EXPECT_EQ(run.controller.status(m).parameters.has_value(), defaultGait) << m;
      EXPECT_EQ(run.controller.status(m).gait, defaultGait ? GaitOrigin::Default : GaitOrigin::None) << m;
    }
  }
}

// Many random scenarios on random trees: after every event, once the modules have had time, every
// working module holds the configuration and key its part really has (never a stale one).
TEST(Reconfiguration, RandomScenariosNeverLeaveAStaleConfiguration) {
  int events = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const auto robot = randomTree(6 + static_cast<int>(seed % 7), seed, cad::defaultModule());
    PortableRandom random(seed * 7919);
    DryRun run(robot);
    run.run(30);
    Wiring plan(*robot);
    std::vector<int> detachedRoots;
    for (int e = 0; e < 6; ++e) {
      const int kind = random.below(3);
      const int m = random.below(robot->moduleCount());
      const std::string context = "seed " + std::to_string(seed) + ", event " + std::to_string(e);
      if (kind == 0) {  // detach a random bolted connector of m
        std::vector<Connector> used;
        for (Connector c : kAllConnectors)
          if (plan.at(m, c)) used.push_back(c);
        if (used.empty()) continue;
        const Connector c = used[static_cast<size_t>(random.below(static_cast<int>(used.size())))];
        detachedRoots.push_back(plan.detach(m, c).module);
        run.controller.detach(m, c);
      } else if (kind == 1 && !detachedRoots.empty()) {  // bolt a detached part onto a free connector elsewhere
        const int root = detachedRoots.back();
        const auto part = plan.partOf(root);
        std::vector<Connector> freeOnRoot, freeOnM;
        for (Connector c : kAllConnectors) {
          if (!plan.at(root, c)) freeOnRoot.push_back(c);
          if (!plan.at(m, c)) freeOnM.push_back(c);
        }
        if (std::find(part.begin(), part.end(), m) != part.end() || freeOnRoot.empty() || freeOnM.empty()) continue;
        const Connector mc = freeOnM[static_cast<size_t>(random.below(static_cast<int>(freeOnM.size())))];
        const Connector rc = freeOnRoot[static_cast<size_t>(random.below(static_cast<int>(freeOnRoot.size())))];
        const int rotation = random.below(4);
        plan.attach(m, mc, root, rc, rotation);
        run.controller.attach(m, mc, root, rc, rotation);
        detachedRoots.pop_back();
      } else if (kind == 2 && !run.controller.failed(static_cast<size_t>(m))) {
        run.controller.fail(m, FailureMode::Freeze, 0);
      } else {
        continue;
      }
      ++events;
      run.run(2L * robot->moduleCount() + kLinkTimeoutSteps + 4);
      expectEveryPartRediscovered(run.controller, context);
    }
  }
  EXPECT_GT(events, 30);
}

TEST(ConcurrentTransport, IdealSettingsGiveTheLockStepSteps) {
  for (const char* file : {"multidof-7-tripod.xml", "multidof-9-quad.xml", "multidof-11-2.xml", "walker-6.xml"}) {
    const auto robot = shipped(file);
    const ProtocolOutcome lockStep = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr});
    TransportSettings forced;
    forced.forceConcurrent = true;
    const ProtocolOutcome concurrent = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr}, forced);
    EXPECT_EQ(concurrent.discoverySteps, lockStep.discoverySteps) << file;
    EXPECT_EQ(concurrent.keySteps, lockStep.keySteps) << file;
    EXPECT_EQ(concurrent.configuration, lockStep.configuration) << file;
  }
}

// The bound stated in the README: with 10 % loss, clocks within ±1 % and random phases, every
// module of a tree of up to 30 modules holds its final, correct key by communication step
// 3·(2·radius + 1) + 6, counted from the start (the ideal: 2·radius + 2).
TEST(ConcurrentTransport, DiscoveryCompletesOnRandomTreesUpToThirtyModulesWithLossDriftAndPhases) {
  long worstMargin = -1000;
  for (int n = 2; n <= 30; ++n)
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const auto robot = randomTree(n, seed, cad::defaultModule());
      SCOPED_TRACE("tree of " + std::to_string(n) + ", seed " + std::to_string(seed));
      const ProtocolOutcome ideal = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr});
      TransportSettings transport;
      transport.loss = 0.1;
      transport.driftPpm = 10000;
      transport.randomPhase = true;
      transport.seed = seed * 1000 + static_cast<std::uint64_t>(n);
      const ProtocolOutcome lossy = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr}, transport);
      ASSERT_TRUE(lossy.discoveryCompleteStep.has_value());
      EXPECT_EQ(lossy.configuration, ideal.configuration);
      for (size_t i = 0; i < ideal.modules.size(); ++i) EXPECT_EQ(lossy.modules[i].key, ideal.modules[i].key) << i;
      const long bound = 3L * (2 * treeRadius(*robot) + 1) + 6;
      EXPECT_LE(*lossy.discoveryCompleteStep, bound);
      worstMargin = std::max(worstMargin, *lossy.discoveryCompleteStep - bound);
    }
  RecordProperty("worst_margin_steps", static_cast<int>(worstMargin));
}

// Issue 23: at heavy loss a run can end with keys (or a signature) the lossless run does not give,
// or still changing. Such a run says it did not settle and claims no step; a run that says it
// settled holds the lossless keys, and its counts are never negative.
TEST(ConcurrentTransport, AtHeavyLossARunEndsAgreedAndStableOrSaysItDidNot) {
  const auto robot = shipped("multidof-7-tripod.xml");
  const ProtocolOutcome lossless = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr});
  int settled = 0, unsettled = 0, wrongAndUnsettled = 0;
  for (double loss : {0.3, 0.6, 0.7})
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      SCOPED_TRACE("loss " + std::to_string(loss) + ", seed " + std::to_string(seed));
      TransportSettings t;
      t.loss = loss;
      t.seed = seed;
      const ProtocolOutcome o = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr}, t);
      bool same = o.configuration == lossless.configuration;
      for (size_t i = 0; i < o.modules.size(); ++i) same = same && o.modules[i].key == lossless.modules[i].key;
      if (o.settled) {
        ++settled;
        EXPECT_TRUE(same) << "a settled run holds the lossless keys";
        EXPECT_TRUE(o.disagreeing.empty());
        ASSERT_TRUE(o.discoverySteps && o.firstCompleteStep && o.discoveryCompleteStep);
        EXPECT_GE(*o.discoverySteps, 0);
        EXPECT_LE(*o.firstCompleteStep, *o.discoveryCompleteStep);
      } else {
        ++unsettled;
        wrongAndUnsettled += !same;
        EXPECT_FALSE(o.discoverySteps.has_value());
        EXPECT_FALSE(o.firstCompleteStep.has_value());
        EXPECT_FALSE(o.discoveryCompleteStep.has_value());
        if (!same) {
          EXPECT_FALSE(o.disagreeing.empty()) << "the modules whose keys are wrong are named";
        }
      }
    }
  // The rule has both sides here: some runs find the robot, some end with wrong keys.
  EXPECT_GT(settled, 0);
  EXPECT_GT(wrongAndUnsettled, 0);
  RecordProperty("unsettled_runs", unsettled);
}

TEST(ConcurrentTransport, TheSameSeedGivesTheSameRunAndAnotherSeedAnotherOne) {
  const auto robot = randomTree(20, 5, cad::defaultModule());
  TransportSettings t;
  t.loss = 0.2;
  t.latencyMs = 30;
  t.duplicate = 0.1;
  t.driftPpm = 5000;
  t.randomPhase = true;
  const auto a = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr}, t);
  const auto b = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr}, t);
  EXPECT_EQ(a.keySteps, b.keySteps);
  t.seed = 2;
  const auto c = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr}, t);
  EXPECT_NE(a.keySteps, c.keySteps);
  EXPECT_EQ(a.configuration, c.configuration);
}

TEST(ThreadMode, GivesTheKeysAndStepsOfTheSequentialRun) {
  std::vector<RobotPtr> robots = {shipped("multidof-7-tripod.xml"), shipped("multidof-11-2.xml"),
                                  shipped("walker-6.xml")};
  for (std::uint64_t seed = 1; seed <= 4; ++seed)
    robots.push_back(randomTree(10 + 5 * static_cast<int>(seed), seed, cad::defaultModule()));
  for (const auto& robot : robots) {
    const ProtocolOutcome sequential = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr});
    const ThreadedOutcome threaded = runProtocolThreaded(robot, ModuleProgramSetup{Protocol::tree(), nullptr});
    EXPECT_EQ(threaded.threads, robot->moduleCount());
    EXPECT_EQ(threaded.dropped, 0u);
    EXPECT_EQ(threaded.protocol.configuration, sequential.configuration) << robot->name();
    EXPECT_EQ(threaded.protocol.keySteps, sequential.keySteps) << robot->name();
    EXPECT_EQ(threaded.protocol.discoverySteps, sequential.discoverySteps) << robot->name();
    for (size_t i = 0; i < sequential.modules.size(); ++i)
      EXPECT_EQ(threaded.protocol.modules[i].key, sequential.modules[i].key) << robot->name() << " module " << i;
  }
}

TEST(ThreadMode, AFullQueueDropsAndSaysSo) {
  const ThreadedOutcome tiny =
      runProtocolThreaded(shipped("multidof-7-tripod.xml"), ModuleProgramSetup{Protocol::tree(), nullptr}, 1);
  EXPECT_GT(tiny.dropped, 0u);
}

}  // namespace
}  // namespace hormodular
