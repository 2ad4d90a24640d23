// SPDX-License-Identifier: GPL-3.0-or-later
// The module firmware's C (firmware/module/) against the C++ tree protocol, and its link frames.
#include "hormodular/hormones/firmware_program.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "frame.h"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "hormones/hormone_frames.hpp"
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
  EXPECT_FALSE(firmwareRunsGaitModel("cpg-feedback"));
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
    hm_module_init(&m, nullptr, HM_MODEL_SINUSOID, 1, 0);
    auto bad = ping;
    bad[corrupt] ^= 0x10;
    feed(m, bad);
    EXPECT_FALSE(linked(m)) << "byte " << corrupt;
    hm_module_link_quiet(&m, 0);
    EXPECT_EQ(m.frames_dropped + m.frames_ignored, 1u) << "byte " << corrupt;
  }
  hm_module m;
  hm_module_init(&m, nullptr, HM_MODEL_SINUSOID, 1, 0);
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
  hm_module_init(&m, nullptr, HM_MODEL_SINUSOID, 1, 0);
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
