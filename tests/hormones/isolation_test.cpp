// SPDX-License-Identifier: GPL-3.0-or-later
// The module controller must see only its ports, its orientation and its clock. This file includes
// nothing but the controller's header and then declares templates with the names of everything the
// controller must not see: if the header ever pulls in the robot description, the simulation or
// another module's state, those declarations clash and this test stops compiling.
#include "hormodular/hormones/module_controller.hpp"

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

// The only way to make one: an orientation and the gait tables it carries.
static_assert(std::is_constructible_v<ModuleController, Orientation, std::shared_ptr<const GaitLibrary>>);
static_assert(!std::is_default_constructible_v<ModuleController>);

// Everything it learns comes through its ports: hand it the pings a tripod centre would receive
// and it works out that it is 31466.
TEST(ModuleIsolation, LearnsItsLocalIdFromItsPortsAlone) {
  ModuleController centre(Orientation{0, 0, 180}, nullptr);
  ModulePorts ports;
  centre.communicate(ports, 0);
  EXPECT_FALSE(centre.localId().has_value());
  for (const auto& port : ports) ASSERT_EQ(port.output.size(), 1u);  // pings out of every connector

  for (auto& port : ports) port.output.clear();
  ports[code(Connector::Right)].input.push_back({Connector::Back, PingHormone{Orientation{-90, 0, 90}}});
  ports[code(Connector::Back)].input.push_back({Connector::Back, PingHormone{Orientation{0, 90, 0}}});
  ports[code(Connector::Left)].input.push_back({Connector::Back, PingHormone{Orientation{90, 0, -90}}});
  centre.communicate(ports, 1);
  ASSERT_TRUE(centre.localId().has_value());
  EXPECT_EQ(centre.localId()->value(), 31466u);
  EXPECT_EQ(centre.role(), ModuleRole::Shoulder);
  for (const auto& port : ports) EXPECT_TRUE(port.input.empty());

  // Leg hormones on all three used connectors: it is the head of a tripod.
  for (auto& port : ports) port.output.clear();
  for (Connector c : {Connector::Right, Connector::Back, Connector::Left}) {
    ports[code(c)].input.push_back({Connector::Back, PingHormone{c == Connector::Back ? Orientation{0, 90, 0}
                                                                : c == Connector::Right ? Orientation{-90, 0, 90}
                                                                                        : Orientation{90, 0, -90}}});
    ports[code(c)].input.push_back({Connector::Back, LegHormone{}});
  }
  centre.communicate(ports, 2);
  EXPECT_TRUE(centre.isHead());
  EXPECT_EQ(centre.configurationId(), 1);
  const auto& out = ports[code(Connector::Left)].output;
  const bool sentHead = std::any_of(out.begin(), out.end(), [](const Hormone& h) {
    const auto* head = std::get_if<HeadHormone>(&h.payload);
    return head && head->configurationId == 1 && head->discriminator == code(Connector::Left);
  });
  EXPECT_TRUE(sentHead);
  EXPECT_TRUE(ports[code(Connector::Front)].output.size() == 1);  // only a ping: nothing is bolted there
}

TEST(ModuleIsolation, IdenticalSituationsGiveIdenticalModules) {
  // Two controllers with the same orientation and the same inputs are indistinguishable: there is
  // no module index or identity to tell them apart.
  ModuleController a(Orientation{0, 0, 0}, nullptr), b(Orientation{0, 0, 0}, nullptr);
  ModulePorts pa, pb;
  for (long step = 0; step < 3; ++step) {
    pa[code(Connector::Back)].input.push_back({Connector::Front, PingHormone{Orientation{0, 90, 0}}});
    pb[code(Connector::Back)].input.push_back({Connector::Front, PingHormone{Orientation{0, 90, 0}}});
    a.communicate(pa, step);
    b.communicate(pb, step);
    ASSERT_EQ(pa[code(Connector::Back)].output, pb[code(Connector::Back)].output);
    for (auto& p : pa) p.output.clear();
    for (auto& p : pb) p.output.clear();
  }
  EXPECT_EQ(a.localId(), b.localId());
  EXPECT_EQ(a.role(), ModuleRole::Leg);
}

}  // namespace
}  // namespace hormodular
