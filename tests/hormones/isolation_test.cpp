// SPDX-License-Identifier: GPL-3.0-or-later
// A module program must see only its ports, its sensors and its clock. This file includes nothing
// but the program interface's header and then declares templates with the names of everything a
// program must not see: if the header ever pulls in the robot description, the simulation or
// another module's state, those declarations clash and this test stops compiling.
#include "hormodular/hormones/module_program.hpp"

namespace hormodular {
template <class>
struct RobotDescription;
template <class>
struct ModuleDescription;
template <class>
struct MujocoModel;
template <class>
struct HormoneController;
template <class>
struct RobotBackend;
}  // namespace hormodular

#include <gtest/gtest.h>

#include <type_traits>

namespace hormodular {
namespace {

// The only way to make one: the protocol and the gait tables it carries (what every module carries).
static_assert(std::is_same_v<decltype(makeModuleProgram(std::declval<const ModuleProgramSetup&>())),
                             std::unique_ptr<ModuleProgram>>);

ModuleSensors facing(Orientation o) {
  ModuleSensors s;
  s.orientation = o;
  return s;
}
ModuleClock step(long k) {
  return ModuleClock{k, 0.1 * static_cast<double>(k), 0.002, std::nullopt};
}

// Everything it learns comes through its ports: hand it the pings a tripod centre would receive
// and it works out that it is 31466.
TEST(ModuleIsolation, LearnsItsLocalIdFromItsPortsAlone) {
  const auto centre = makeModuleProgram({Protocol::thesis(), nullptr});
  const ModuleSensors sensors = facing(Orientation{0, 0, 180});
  ModulePorts ports;
  centre->communicate(ports, step(0), sensors);
  EXPECT_FALSE(centre->status().localId.has_value());
  for (const auto& port : ports) ASSERT_EQ(port.output.size(), 1u);  // pings out of every connector

  for (auto& port : ports) port.output.clear();
  ports[code(Connector::Right)].input.push_back({Connector::Back, PingHormone{Orientation{-90, 0, 90}}});
  ports[code(Connector::Back)].input.push_back({Connector::Back, PingHormone{Orientation{0, 90, 0}}});
  ports[code(Connector::Left)].input.push_back({Connector::Back, PingHormone{Orientation{90, 0, -90}}});
  centre->communicate(ports, step(1), sensors);
  ASSERT_TRUE(centre->status().localId.has_value());
  EXPECT_EQ(centre->status().localId->value(), 31466u);
  EXPECT_EQ(centre->status().role, ModuleRole::Shoulder);
  for (const auto& port : ports) EXPECT_TRUE(port.input.empty());

  // Leg hormones on all three used connectors: it is the head of a tripod.
  for (auto& port : ports) port.output.clear();
  for (Connector c : {Connector::Right, Connector::Back, Connector::Left}) {
    ports[code(c)].input.push_back({Connector::Back, PingHormone{c == Connector::Back    ? Orientation{0, 90, 0}
                                                                 : c == Connector::Right ? Orientation{-90, 0, 90}
                                                                                         : Orientation{90, 0, -90}}});
    ports[code(c)].input.push_back({Connector::Back, LegHormone{}});
  }
  centre->communicate(ports, step(2), sensors);
  EXPECT_TRUE(centre->status().isHead);
  EXPECT_EQ(centre->status().configuration, 1u);
  const auto& out = ports[code(Connector::Left)].output;
  const bool sentHead = std::any_of(out.begin(), out.end(), [](const Hormone& h) {
    const auto* head = std::get_if<HeadHormone>(&h.payload);
    return head && head->configurationId == 1 && head->discriminator == code(Connector::Left);
  });
  EXPECT_TRUE(sentHead);
  EXPECT_TRUE(ports[code(Connector::Front)].output.size() == 1);  // only a ping: nothing is bolted there
}

class IdenticalSituations : public ::testing::TestWithParam<Protocol> {};

TEST_P(IdenticalSituations, GiveIdenticalModules) {
  // Two programs with the same sensors and the same inputs are indistinguishable: there is no
  // module index or identity to tell them apart.
  const auto a = makeModuleProgram({GetParam(), nullptr}), b = makeModuleProgram({GetParam(), nullptr});
  ModulePorts pa, pb;
  for (long k = 0; k < 3; ++k) {
    pa[code(Connector::Back)].input.push_back({Connector::Front, PingHormone{Orientation{0, 90, 0}}});
    pb[code(Connector::Back)].input.push_back({Connector::Front, PingHormone{Orientation{0, 90, 0}}});
    a->communicate(pa, step(k), facing({}));
    b->communicate(pb, step(k), facing({}));
    ASSERT_EQ(pa[code(Connector::Back)].output, pb[code(Connector::Back)].output);
    for (auto& p : pa) p.output.clear();
    for (auto& p : pb) p.output.clear();
  }
  EXPECT_EQ(a->status().localId, b->status().localId);
  EXPECT_EQ(a->status().role, ModuleRole::Leg);
}

INSTANTIATE_TEST_SUITE_P(Protocols, IdenticalSituations, ::testing::Values(Protocol::thesis(), Protocol::tree()),
                         [](const auto& info) { return protocolName(info.param); });

}  // namespace
}  // namespace hormodular
