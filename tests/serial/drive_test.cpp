// SPDX-License-Identifier: GPL-3.0-or-later
// The real firmware in emulated boards, driven through the serial backend exactly as `drive` does.
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <span>

#include "hormodular/board/emulated_board.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/serial/serial_backend.hpp"
#include "hormodular/serial/wire.hpp"
#include "protocol.h"
#include "test_names.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

std::vector<std::string> firmware(int boards) {
  std::vector<std::string> elfs = {HORMODULAR_MASTER_ELF};
  if (boards == 2) elfs.push_back(HORMODULAR_SLAVE_ELF);
  return elfs;
}

// As tests/board/board_test.cpp and the README: within 3.5 µs of the commanded width.
constexpr double kPulseToleranceUs = 3.5;

struct DriveCase {
  const char* robot;
  int boards;
};

class Drive : public ::testing::TestWithParam<DriveCase> {};

// After driving the robot with the hormone controller for a few seconds, every servo's last pulse
// width is the last commanded angle's (within 3.5 us).
TEST_P(Drive, LastPulseWidthsMatchTheLastCommandedAngles) {
  const auto [robotFile, boards] = GetParam();
  EmulatedBoards emulated(firmware(boards));
  const auto robot = loadRobotFile(kSource / "robots" / robotFile).robot;
  const auto gaits = std::make_shared<GaitLibrary>(readGaitLibrary(kSource / "gaits/evolved", {}, nullptr));
  HormoneController controller(robot, {Protocol::thesis(), gaits});
  RunOptions options;
  options.duration = 2.0;
  const double period = chooseUpdatePeriod(0.002, robot->moduleCount(), options.communicationPeriod, nullptr);
  SerialBackend board(emulated.ptyPath(), robot->moduleCount(), SerialOptions{period});  // its step: the control period
  runController(board, controller, options);
  ASSERT_TRUE(controller.discoveryCompleteStep().has_value());
  // Let the last frame arrive (every byte sent taken by the master's UART: a loaded machine may
  // keep it in the pty for a while), then two full servo frames (20 ms each) go out.
  ASSERT_TRUE(emulated.waitForBytesReceived(static_cast<uint64_t>(board.bytesWritten()), std::chrono::seconds(10)));
  emulated.waitForSimulatedTime(emulated.simulatedSeconds() + 0.05);
  const auto commanded = board.jointAngles();
  for (int j = 0; j < wire::kMaxJoints && j < 8 * boards; ++j) {
    const double angle =
        j < robot->moduleCount() ? wire::servoAngle(commanded[static_cast<size_t>(j)]) : HM_ANGLE_START;
    const double expected = hm_pulse_us(static_cast<unsigned char>(angle));
    EXPECT_NEAR(emulated.pulseWidthsUs(j / 8)[static_cast<size_t>(j % 8)], expected, kPulseToleranceUs)
        << "joint " << j;
  }
  EXPECT_EQ(board.unexpectedBytes(), 0);
  const auto status = board.status();
  EXPECT_EQ(status.rejected, 0);
  if (boards == 2) {
    EXPECT_EQ(board.status(true).rejected, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, Drive,
                         ::testing::Values(DriveCase{"multidof-7-tripod.xml", 1}, DriveCase{"multidof-9-quad.xml", 2},
                                           DriveCase{"multidof-11-2.xml", 2}),
                         [](const auto& info) { return hormodular::testing::testName(info.param.robot); });

// Pulls the cable (unplugs the emulated board) from inside the control loop, at a known frame.
class PullCableAt final : public RobotController {
 public:
  PullCableAt(RobotController& inner, double at, EmulatedBoards& boards, const SerialBackend& link)
      : inner_(inner), at_(at), boards_(boards), link_(link) {}
  void communicate(long step, const ControlTick& tick, const RobotSensors& sensors) override {
    inner_.communicate(step, tick, sensors);
  }
  void jointTargets(const ControlTick& tick, const RobotSensors& sensors, std::span<double> degrees) override {
    inner_.jointTargets(tick, sensors, degrees);
    if (!framesWhenPulled_ && tick.time >= at_) {
      boards_.unplug();
      framesWhenPulled_ = link_.framesSent();
      timeWhenPulled_ = link_.time();
    }
  }
  void deliver(long step) override { inner_.deliver(step); }
  std::optional<long> framesWhenPulled_;
  double timeWhenPulled_ = 0;

 private:
  RobotController& inner_;
  double at_;
  EmulatedBoards& boards_;
  const SerialBackend& link_;
};

// README: `drive` "ends with a clear error within one period when the port goes away": not one more
// frame goes out after the cable is pulled.
TEST(Drive, PulledCableEndsTheRunWithinOnePeriod) {
  EmulatedBoards emulated(firmware(1));
  const auto robot = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  const auto gaits = std::make_shared<GaitLibrary>(readGaitLibrary(kSource / "gaits/evolved", {}, nullptr));
  HormoneController hormones(robot, {Protocol::thesis(), gaits});
  SerialBackend board(emulated.ptyPath(), robot->moduleCount());
  PullCableAt controller(hormones, 0.2, emulated, board);
  RunOptions options;
  options.duration = 10.0;
  // The control period: the board's update period (one frame per control step).
  try {
    runController(board, controller, options);
    ADD_FAILURE() << "the run went on without its board";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the serial port went away"), std::string::npos) << e.what();
  }
  ASSERT_TRUE(controller.framesWhenPulled_.has_value());
  EXPECT_EQ(*controller.framesWhenPulled_, 100);  // 0.2 s of 2 ms frames went out before
  EXPECT_EQ(board.framesSent(), *controller.framesWhenPulled_);
  EXPECT_LT(board.time() - controller.timeWhenPulled_, SerialOptions{}.updatePeriod);
}

TEST(Drive, NoBannerIsAClearError) {
  // A port with something silent behind it: no "Ok!" within the boot timeout.
  int master = -1, slave = -1;
  char name[256] = "";
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  ::close(slave);
  try {
    SerialBackend board(name, 7, SerialOptions{0.002, std::chrono::milliseconds(300)});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no \"Ok!\" from the board within 300 ms"), std::string::npos) << e.what();
  }
  ::close(master);
  // No port at all.
  EmulatedBoards emulated(firmware(1));
  emulated.unplug();
  EXPECT_THROW(SerialBackend(emulated.ptyPath(), 7, SerialOptions{0.002, std::chrono::milliseconds(300)}), Error);
}

TEST(Drive, LedAndStatus) {
  EmulatedBoards emulated(firmware(1));
  SerialBackend board(emulated.ptyPath(), 1);
  EXPECT_FALSE(board.status().led);
  board.toggleLed();
  EXPECT_TRUE(board.status().led);
  EXPECT_TRUE(emulated.led(0));
}

}  // namespace
}  // namespace hormodular
