// SPDX-License-Identifier: GPL-3.0-or-later
// The two transports apart from the controller: the wires (lock-step delivery) and the concurrent
// transport (own clocks, hormones in flight).
#include <gtest/gtest.h>

#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "hormones/concurrent_transport.hpp"
#include "hormones/hormone_links.hpp"

namespace hormodular {
namespace {

// A snake of three: module i's front is bolted to module i+1's back.
struct Snake {
  RobotPtr robot = snake(3);
  std::vector<ModulePorts> ports = std::vector<ModulePorts>(3);
  std::vector<std::optional<FailureMode>> failure = std::vector<std::optional<FailureMode>>(3);
  Hormone ping() const { return Hormone{Connector::Front, PingHormone{}}; }
  std::vector<Hormone>& out(int module, Connector c) { return ports[static_cast<size_t>(module)][code(c)].output; }
  std::vector<Hormone>& in(int module, Connector c) { return ports[static_cast<size_t>(module)][code(c)].input; }
};

TEST(HormoneLinks, LockStepDeliversOnlyAcrossBoltedConnectorsAndStampsTheTime) {
  Snake s;
  HormoneLinks links(*s.robot, TransportSettings{});
  std::vector<DeliveredHormone> trace;
  links.onDelivery([&](const DeliveredHormone& d) { trace.push_back(d); });
  s.out(0, Connector::Front).push_back(s.ping());
  s.out(0, Connector::Left).push_back(s.ping());  // nothing bolted there: into the air
  links.deliverLockStep(4, 0.4, s.ports, s.failure);
  ASSERT_EQ(s.in(1, Connector::Back).size(), 1u);
  EXPECT_DOUBLE_EQ(s.in(1, Connector::Back).front().arrivedAt, 0.4);
  EXPECT_TRUE(s.out(0, Connector::Front).empty());
  EXPECT_TRUE(s.out(0, Connector::Left).empty());
  ASSERT_EQ(trace.size(), 1u);
  EXPECT_EQ(trace[0].step, 4);
  EXPECT_EQ(trace[0].toModule, 1);
  EXPECT_EQ(links.maxPayloadBytes(), payloadBytes(s.ping()));

  // A failed module hears nothing; a detached link carries nothing.
  s.failure[2] = FailureMode::Limp;
  s.out(1, Connector::Front).push_back(s.ping());
  links.wiring().detach(0, Connector::Front);
  s.out(0, Connector::Front).push_back(s.ping());
  links.deliverLockStep(5, 0.5, s.ports, s.failure);
  EXPECT_TRUE(s.in(2, Connector::Back).empty());
  EXPECT_EQ(s.in(1, Connector::Back).size(), 1u);  // only the first step's
}

TEST(HormoneLinks, ALinkLossAppliesToBothEndsAndAddsToTheTransports) {
  Snake s;
  TransportSettings settings;
  settings.loss = 0.5;
  HormoneLinks links(*s.robot, settings);
  links.setLinkLoss(0, Connector::Front, 0.5);
  EXPECT_DOUBLE_EQ(links.lossOn(0, Connector::Front), 0.75);
  EXPECT_DOUBLE_EQ(links.lossOn(1, Connector::Back), 0.75);
  EXPECT_DOUBLE_EQ(links.lossOn(1, Connector::Front), 0.5);
  links.setLinkLoss(1, Connector::Back, 1.0);
  for (int i = 0; i < 50; ++i) s.out(0, Connector::Front).push_back(s.ping());
  links.deliverLockStep(0, 0, s.ports, s.failure);
  EXPECT_TRUE(s.in(1, Connector::Back).empty());
}

TEST(ConcurrentTransport, AHormoneArrivesAfterItsLatencyUnlessUnboltedOnTheWay) {
  Snake s;
  TransportSettings settings;
  settings.latencyMs = 10;  // each hormone takes 5 to 15 ms
  HormoneLinks links(*s.robot, settings);
  ConcurrentTransport transport(3, links);
  // Exact clocks, no random phase: every module is due at 0, in module order.
  const auto first = transport.next(0);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->module, 0u);
  EXPECT_DOUBLE_EQ(first->time, 0);
  s.out(0, Connector::Front).push_back(s.ping());
  transport.send(0, 0.0, links, s.ports[0]);
  EXPECT_TRUE(s.out(0, Connector::Front).empty());
  transport.deliverBefore(0.005, links, s.ports, s.failure);
  EXPECT_TRUE(s.in(1, Connector::Back).empty());
  transport.deliverBefore(0.015 + 1e-12, links, s.ports, s.failure);
  ASSERT_EQ(s.in(1, Connector::Back).size(), 1u);
  const double arrived = s.in(1, Connector::Back).front().arrivedAt;
  EXPECT_GE(arrived, 0.005);
  EXPECT_LE(arrived, 0.015);

  s.out(0, Connector::Front).push_back(s.ping());
  transport.send(0, 0.1, links, s.ports[0]);
  links.wiring().detach(0, Connector::Front);
  transport.deliverBefore(1.0, links, s.ports, s.failure);
  EXPECT_EQ(s.in(1, Connector::Back).size(), 1u);
}

TEST(ConcurrentTransport, EachModuleKeepsItsOwnClock) {
  Snake s;
  TransportSettings settings;
  settings.forceConcurrent = true;
  HormoneLinks links(*s.robot, settings);
  ConcurrentTransport transport(3, links);
  for (size_t m = 0; m < 3; ++m) {
    const auto due = transport.next(0);
    ASSERT_TRUE(due);
    EXPECT_EQ(due->module, m);
    transport.stepDone(m);
  }
  EXPECT_FALSE(transport.next(0.05));   // the next steps are at t_comm = 0.1 s
  transport.setClockPpm(1, 1e5, 0.05);  // 10 % fast from 0.05 s
  const auto due = transport.next(0.1);
  ASSERT_TRUE(due);
  EXPECT_EQ(due->module, 1u);
  EXPECT_NEAR(due->time, 0.05 + 0.05 / 1.1, 1e-12);
  EXPECT_NEAR(transport.localTime(1, 1.05), 0.05 + 1.0 * 1.1, 1e-12);
  EXPECT_EQ(transport.stepContaining(0.25), 2);
  EXPECT_EQ(transport.firstStepFrom(0.25), 3);
  EXPECT_EQ(transport.firstStepFrom(0.2), 2);
}

}  // namespace
}  // namespace hormodular

namespace hormodular {
namespace {

// A backend that only keeps time, for runs whose joints nobody looks at.
class StillRobot final : public RobotBackend {
 public:
  explicit StillRobot(int joints) : joints_(joints) {}
  int jointCount() const override { return joints_; }
  void setJointTargets(std::span<const double>) override {}
  void advance(double seconds) override { time_ += seconds; }
  double time() const override { return time_; }
  std::vector<double> jointAngles() const override { return std::vector<double>(static_cast<size_t>(joints_), 0.0); }
  std::vector<ModulePose> modulePoses() const override { return {}; }
  std::optional<double> distanceTravelled() const override { return std::nullopt; }

 private:
  int joints_;
  double time_ = 0;
};

TEST(ConcurrentTransport, ARunMustCommunicateAtThePeriodTheModulesKeep) {
  const RobotPtr robot = snake(3);
  TransportSettings transport;
  transport.driftPpm = 100;
  transport.commPeriod = 0.2;
  HormoneController modules(robot, {Protocol::tree(), nullptr}, transport);
  EXPECT_EQ(modules.ownCommunicationPeriod(), 0.2);
  StillRobot still(3);
  RunOptions options;
  options.duration = 1.0;  // t_comm 0.1 s by default
  try {
    runController(still, modules, options);
    ADD_FAILURE() << "a 0.1 s run drove modules that keep 0.2 s";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("communication period 0.1 s is not the one the modules keep on their own "
                                         "clocks, 0.2 s"),
              std::string::npos)
        << e.what();
  }
  options.communicationPeriod = 0.2;
  EXPECT_EQ(runController(still, modules, options).communicationSteps, 5);
  // In lock step the run's communicate() is the modules' step: any period the loop can count.
  HormoneController lockStep(robot, {Protocol::tree(), nullptr}, TransportSettings{});
  EXPECT_FALSE(lockStep.ownCommunicationPeriod());
  options.communicationPeriod = 0.05;
  StillRobot other(3);
  EXPECT_EQ(runController(other, lockStep, options).communicationSteps, 20);
}

}  // namespace
}  // namespace hormodular
