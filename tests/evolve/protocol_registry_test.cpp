// SPDX-License-Identifier: GPL-3.0-or-later
// A protocol defined only here — one ModuleProgram, one ProtocolDefinition, one registerProtocol()
// — goes through the library's discover (dry run), simulate (the hormone controller in MuJoCo,
// gait folder written and read back) and evolve paths without the library knowing it.
//
// The "centroid" protocol: every module sends out of each connector, in a message of its own
// (CustomHormone), the number of modules on its side of the tree once its other neighbours have
// told it theirs; a module that has heard from every neighbour knows the robot's size N, and the
// module whose every branch holds fewer than N/2 modules is the head. The configuration is N, a
// module's key its local ID (modules that look alike share one).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>

#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/keyed_gait.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "two_part_run.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;
constexpr std::uint8_t kSizeMessage = 0x51;

struct SideSize {
  std::uint16_t modules = 0;
};

class CentroidProgram final : public ModuleProgram {
 public:
  explicit CentroidProgram(const ModuleProgramSetup& setup) : setup_(setup) {}

  void communicate(ModulePorts& ports, const ModuleClock& clock, const ModuleSensors& sensors) override {
    imu_ = sensors.orientation;
    if (clock.step >= 1) {
      links_ = readPingLinks(ports, imu_);
      localId_ = localIdOf(links_);
    }
    for (Connector c : kAllConnectors)
      for (const Hormone& h : ports[code(c)].input)
        if (const auto* custom = std::get_if<CustomHormone>(&h.payload))
          if (const auto size = custom->as<SideSize>(kSizeMessage)) sides_[code(c)] = size->modules;
    int heard = 0, used = 0, total = 1, largest = 0;
    for (Connector c : kAllConnectors) {
      if (!links_[code(c)]) continue;
      ++used;
      if (sides_[code(c)]) {
        ++heard;
        total += *sides_[code(c)];
        largest = std::max(largest, static_cast<int>(*sides_[code(c)]));
      }
    }
    for (Connector out : kAllConnectors) {
      if (!links_[code(out)]) continue;
      int side = 1;
      bool complete = true;
      for (Connector c : kAllConnectors)
        if (c != out && links_[code(c)]) {
          if (!sides_[code(c)]) complete = false;
          side += sides_[code(c)].value_or(0);
        }
      if (complete)
        ports[code(out)].output.push_back(
            {out, CustomHormone::of(kSizeMessage, SideSize{static_cast<std::uint16_t>(side)})});
    }
    for (Connector c : kAllConnectors) ports[code(c)].output.push_back({c, PingHormone{imu_}});
    gait_.communicate(ports, clock, setup_.linkLatency);
    for (auto& port : ports) port.input.clear();
    if (localId_ && heard == used && clock.step >= 2) {
      size_ = total;
      head_ = 2 * largest < total;
      if (setup_.gaits)
        if (const auto entry = setup_.gaits->find(static_cast<std::uint64_t>(total), localId_->value())) {
          gait_.set(*setup_.gaitModel, entry->params, entry->frequency, GaitOrigin::Table, clock);
          if (!discovered_) discovered_ = clock.step;
        }
    }
  }
  double control(const ModuleClock& clock, const ModuleSensors& sensors) override {
    return gait_.control(clock, sensors);
  }
  ModuleStatus status() const override {
    ModuleStatus s;
    s.localId = localId_;
    s.isHead = head_;
    if (size_) {
      s.configuration = static_cast<std::uint64_t>(*size_);
      s.key = localId_->value();
    }
    s.parameters = gait_.parameters();
    s.gait = gait_.origin();
    s.discoveredStep = discovered_;
    return s;
  }

 private:
  ModuleProgramSetup setup_;
  Orientation imu_;
  std::array<std::optional<PingLink>, kConnectorCount> links_;
  std::array<std::optional<std::uint16_t>, kConnectorCount> sides_;
  std::optional<LocalId> localId_;
  std::optional<int> size_;
  bool head_ = false;
  std::optional<long> discovered_;
  ModuleGait gait_;
};

class CentroidDefinition final : public ProtocolDefinition {
 public:
  std::string name() const override { return "centroid"; }
  std::string help() const override { return "the module with no branch of half the robot leads (a test's own)"; }
  std::unique_ptr<ModuleProgram> makeProgram(const ModuleProgramSetup& setup) const override {
    return std::make_unique<CentroidProgram>(setup);
  }
  std::string configurationText(std::uint64_t configuration) const override {
    return std::to_string(configuration) + " modules";
  }
  bool uniqueKeys() const override { return false; }
};

Protocol centroid() {
  static const Protocol protocol = [] {
    Protocol p(std::make_shared<CentroidDefinition>());
    registerProtocol(p);
    return p;
  }();
  return protocol;
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("hormodular-registry-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(ProtocolRegistry, ANewProtocolIsFoundByName) {
  const Protocol p = centroid();
  EXPECT_EQ(findProtocol("centroid"), p);
  EXPECT_EQ(protocolNamesText(), "centroid, thesis or tree");
  EXPECT_EQ(findProtocol("thesis"), Protocol::thesis());
  EXPECT_FALSE(findProtocol("no-such-protocol"));
  EXPECT_THROW(Protocol(nullptr), Error);
}

TEST(ProtocolRegistry, ItsDiscoveryRunsThroughTheLibrarysDryRun) {
  const auto tripod = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  const ProtocolOutcome outcome = runProtocolDry(tripod, ModuleProgramSetup{centroid(), nullptr});
  EXPECT_TRUE(outcome.settled);
  ASSERT_EQ(outcome.configuration, 7u);
  EXPECT_EQ(outcome.headModule, 0);
  EXPECT_EQ(outcome.heads.size(), 1u);
  EXPECT_EQ(outcome.maxPayloadBytes, 3u);  // ping 3, its own message 2
  EXPECT_EQ(configurationText(centroid(), *outcome.configuration), "7 modules");
  const auto keys = protocolKeys(outcome, *tripod);
  for (int m = 0; m < 7; ++m) EXPECT_EQ(keys[static_cast<size_t>(m)], tripod->module(m).localId.value());
}

TEST(ProtocolRegistry, ItsGaitFolderIsWrittenReadAndWalked) {
  const auto tripod = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  // The tripod's tree gait, with the modules that look alike (the three legs) on one set: keys are
  // local IDs here.
  Genotype genotype = readGenotype(kSource / "gaits/tree/multidof-7-tripod.genotype", 7, nullptr);
  for (int m = 0; m < 7; ++m)
    for (int first = 0; first < m; ++first)
      if (tripod->module(first).localId == tripod->module(m).localId) {
        genotype.modules[static_cast<size_t>(m)] = genotype.modules[static_cast<size_t>(first)];
        break;
      }
  const KeyedGait gait = keyGenotype(tripod, genotype, centroid());
  EXPECT_EQ(gait.configuration, 7u);
  const auto folder = scratch("gaits");
  writeKeyedGait(gait, folder);
  EXPECT_EQ(gaitFolderProtocol(folder), centroid());
  EXPECT_EQ(readTextFile(folder / "index.txt").rfind("# hormodular gait folder for the centroid protocol", 0), 0u);
  const auto gaits = std::make_shared<GaitLibrary>(readGaitLibrary(folder, {}, nullptr));
  EXPECT_EQ(gaits->protocol, centroid());
  HormoneController controller(tripod, ModuleProgramSetup{centroid(), gaits});
  MujocoSimulation sim(MujocoModel::build(tripod, {}));
  RunOptions options;
  options.duration = 10;
  const double speed = *runController(sim, controller, options).speed;
  OpenLoopController openLoop(genotype);
  MujocoSimulation reference(MujocoModel::build(tripod, {}));
  const double openLoopSpeed = *runController(reference, openLoop, options).speed;
  EXPECT_GT(speed, 0.01) << "it walks, keyed by the new protocol";
  EXPECT_NEAR(speed, openLoopSpeed, 0.25 * openLoopSpeed) << "the gait the genotype says, from 0.3 s on";
  for (const auto& m : controller.statuses()) EXPECT_EQ(m.gait, GaitOrigin::Table);
  // A folder naming a protocol this program does not know is refused with its line.
  std::string index = readTextFile(folder / "index.txt");
  index.replace(index.find("centroid"), 8, "martian");
  writeFileAtomically(folder / "index.txt", index);
  EXPECT_THROW(readGaitLibrary(folder, {}, nullptr), Error);
  std::filesystem::remove_all(folder);
}

// A run of a user's protocol is found again by the protocol's name in run.json: stopped after its
// first generation and resumed, it goes on to the uninterrupted run's result bit for bit.
TEST(ProtocolRegistry, ItEvolvesAndResumesByName) {
  EvolutionConfig c;
  c.population = 8;
  c.generations = 2;
  c.evaluationTime = 2;
  c.seed = 3;
  c.protocol = centroid();
  const auto robotFile = kSource / "robots/multidof-7-tripod.xml";
  const auto tripod = loadRobotFile(robotFile).robot;
  std::set<std::uint32_t> localIds;
  for (int m = 0; m < 7; ++m) localIds.insert(tripod->module(m).localId.value());
  const auto whole = scratch("whole");
  auto reference = EvolutionRun::create(whole, robotFile, c, false, pagmo::bfe(ThreadEvaluator{1}));
  reference.run();
  EXPECT_EQ(reference.problem().parameterSets(), static_cast<int>(localIds.size()));  // one set per local ID
  const auto folder = scratch("run");
  const EvolutionRun resumed = testing::runInTwoParts(folder, robotFile, c);
  EXPECT_EQ(resumed.problem().protocol(), centroid());
  EXPECT_NE(readTextFile(folder / "run.json").find("\"protocol\": \"centroid\""), std::string::npos);
  testing::expectSameRun(resumed, reference, "centroid");
  EXPECT_EQ(gaitFolderProtocol(folder), centroid());
  const GaitLibrary gaits = readGaitLibrary(folder, {}, nullptr);
  EXPECT_EQ(gaits.tables.at(7).rows().size(), localIds.size());
  std::filesystem::remove_all(whole);
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace hormodular
