// SPDX-License-Identifier: GPL-3.0-or-later
// The real firmware on the emulated boards, driven through the pty as the host drives the real board.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "hormodular/board/emulated_board.hpp"
#include "protocol.h"

namespace hormodular {
namespace {

using Bytes = std::vector<uint8_t>;
using namespace std::chrono_literals;

const std::string kMaster = HORMODULAR_MASTER_ELF;
const std::string kSlave = HORMODULAR_SLAVE_ELF;

BoardOptions fast() {
  BoardOptions o;
  o.realtime = false;
  return o;
}

// The README's figure: pulses measured on the pins are within 3.5 µs of the commanded width (the
// largest error seen is 3.4 µs, the timer interrupt's latency at 16 MHz).
constexpr double kPulseToleranceUs = 3.5;

double expectedPulse(int angle) {
  return HM_PULSE_MIN_US + angle * (HM_PULSE_MAX_US - HM_PULSE_MIN_US) / HM_ANGLE_MAX;
}

// The host's end: opened and set up as the serial backend opens the board's port.
class Host {
 public:
  explicit Host(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY);
    if (fd_ < 0) throw std::runtime_error("cannot open " + path);
    termios tio{};
    ::tcgetattr(fd_, &tio);
    ::cfmakeraw(&tio);
    ::cfsetispeed(&tio, B57600);
    ::cfsetospeed(&tio, B57600);
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    ::tcsetattr(fd_, TCSANOW, &tio);
    ::tcflush(fd_, TCIOFLUSH);  // a host that flushes on open must still see "Ok!"
  }
  ~Host() { close(); }
  Host(const Host&) = delete;
  Host& operator=(const Host&) = delete;

  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  int fd() const { return fd_; }

  void send(const Bytes& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
      if (n <= 0) throw std::runtime_error("write to the pty failed");
      done += static_cast<std::size_t>(n);
    }
  }

  // Up to `count` bytes, waiting at most `timeout` (wall clock) for them.
  Bytes read(std::size_t count, std::chrono::milliseconds timeout = 3000ms) {
    Bytes got;
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (got.size() < count) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
      if (left.count() <= 0) break;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) break;
      uint8_t buffer[256];
      const ssize_t n = ::read(fd_, buffer, std::min(sizeof buffer, count - got.size()));
      if (n <= 0) break;
      got.insert(got.end(), buffer, buffer + n);
    }
    return got;
  }

  // Everything that arrives until the line has been quiet for `quiet`.
  Bytes drain(std::chrono::milliseconds quiet = 100ms) {
    Bytes got;
    for (;;) {
      Bytes more = read(4096, quiet);
      if (more.empty()) return got;
      got.insert(got.end(), more.begin(), more.end());
    }
  }

 private:
  int fd_ = -1;
};

struct Status {
  uint8_t tag = 0;
  std::array<int, 8> angles{};
  int led = 0, rejected = 0, timeouts = 0;
};

Status parseStatus(const Bytes& b, std::size_t at = 0) {
  Status s;
  if (b.size() < at + HM_STATUS_LENGTH) {
    ADD_FAILURE() << "short status answer: " << b.size() - std::min(b.size(), at) << " bytes";
    return s;
  }
  s.tag = b[at];
  for (int c = 0; c < 8; ++c) s.angles[c] = b[at + 1 + c];
  s.led = b[at + 9];
  s.rejected = b[at + 10];
  s.timeouts = b[at + 11];
  return s;
}

Status queryStatus(Host& host) {
  host.send({HM_CMD_STATUS});
  const Bytes answer = host.read(HM_STATUS_LENGTH);
  EXPECT_EQ(answer.size(), static_cast<std::size_t>(HM_STATUS_LENGTH));
  Status s = parseStatus(answer);
  EXPECT_EQ(s.tag, HM_CMD_STATUS);
  return s;
}

Status querySlaveStatus(Host& host) {
  host.send({HM_CMD_RELAY, 1, HM_CMD_STATUS});
  const Bytes answer = host.read(1 + HM_STATUS_LENGTH);
  EXPECT_EQ(answer.size(), static_cast<std::size_t>(1 + HM_STATUS_LENGTH));
  EXPECT_EQ(answer.empty() ? 0 : answer[0], HM_CMD_RELAY);
  return parseStatus(answer, 1);
}

// The master's answer to a status query comes after it executed (and relayed) everything sent
// before; a few more milliseconds let the slave's main loop run the relayed commands (a set-all
// takes it ~0.45 ms). See RelayedStatusRightAfterARelayedCommandIsCurrent for why.
void settleSlave(Host& host, const EmulatedBoards& boards) {
  EXPECT_EQ(queryStatus(host).tag, HM_CMD_STATUS);
  boards.waitForSimulatedTime(boards.simulatedSeconds() + 0.005);
}

void expectBanner(Host& host) {
  const Bytes banner = host.read(3);
  EXPECT_EQ(std::string(banner.begin(), banner.end()), HM_BANNER);
}

// Two full servo frames of simulated time, so that every channel pulsed with its latest width.
void waitFrames(const EmulatedBoards& boards) {
  boards.waitForSimulatedTime(boards.simulatedSeconds() + 2.5 * HM_FRAME_US / 1e6);
}

void expectPulses(const EmulatedBoards& boards, int board, const std::array<int, 8>& angles) {
  const auto widths = boards.pulseWidthsUs(board);
  for (int c = 0; c < 8; ++c)
    EXPECT_NEAR(widths[c], expectedPulse(angles[c]), kPulseToleranceUs) << "board " << board << " channel " << c;
}

const std::array<int, 8> kCentred = {90, 90, 90, 90, 90, 90, 90, 90};

TEST(EmulatedBoard, HeldInResetUntilTheHostOpensThenSaysOk) {
  EmulatedBoards boards({kMaster}, fast());
  EXPECT_EQ(boards.boards(), 1);
  EXPECT_THROW(boards.pulseWidthsUs(1), std::out_of_range);
  EXPECT_EQ(boards.ptyPath().rfind("/dev/pts/", 0), 0u) << boards.ptyPath();
  ASSERT_TRUE(boards.waitUntilHeldForHost(10s)) << "the boards never noticed that nobody has the port open";
  EXPECT_EQ(boards.simulatedSeconds(), 0.0);  // nobody listening yet: not booted
  Host host(boards.ptyPath());
  expectBanner(host);
  EXPECT_GT(boards.simulatedSeconds(), 0.0);
}

TEST(EmulatedBoard, BytesSentBeforeTheBannerAreKept) {
  EmulatedBoards boards({kMaster}, fast());
  Host host(boards.ptyPath());
  host.send({HM_CMD_SET_JOINT, 0, 10});  // before the firmware has even enabled its UART
  expectBanner(host);
  EXPECT_EQ(queryStatus(host).angles[0], 10);
}

TEST(EmulatedBoard, SeveralBoardsInOneProcess) {
  EmulatedBoards a({kMaster}, fast());
  EmulatedBoards b({kMaster, kSlave}, fast());
  EXPECT_NE(a.ptyPath(), b.ptyPath());
  Host hostA(a.ptyPath());
  Host hostB(b.ptyPath());
  expectBanner(hostA);
  expectBanner(hostB);
  hostA.send({HM_CMD_TOGGLE_LED});
  EXPECT_EQ(queryStatus(hostA).led, 1);
  EXPECT_EQ(queryStatus(hostB).led, 0);
}

TEST(EmulatedBoard, BootsWithEveryServoCentred) {
  EmulatedBoards boards({kMaster}, fast());
  Host host(boards.ptyPath());
  expectBanner(host);
  waitFrames(boards);
  expectPulses(boards, 0, kCentred);
  EXPECT_FALSE(boards.led(0));
  const Status s = queryStatus(host);
  for (int c = 0; c < 8; ++c) EXPECT_EQ(s.angles[c], 90);
  EXPECT_EQ(s.led, 0);
  EXPECT_EQ(s.rejected, 0);
  EXPECT_EQ(s.timeouts, 0);
}

TEST(EmulatedBoard, SetAllMovesEveryServo) {
  EmulatedBoards boards({kMaster}, fast());
  Host host(boards.ptyPath());
  expectBanner(host);
  const std::array<int, 8> angles = {0, 45, 90, 135, 180, 10, 170, 33};
  Bytes command = {HM_CMD_SET_ALL};
  for (int a : angles) command.push_back(static_cast<uint8_t>(a));
  host.send(command);
  const Status s = queryStatus(host);  // answered after the command was executed
  for (int c = 0; c < 8; ++c) EXPECT_EQ(s.angles[c], angles[c]);
  waitFrames(boards);
  expectPulses(boards, 0, angles);
  EXPECT_EQ(boards.bytesReceived(), command.size() + 1);
}

TEST(EmulatedBoard, SetJointMovesOneServo) {
  EmulatedBoards boards({kMaster}, fast());
  Host host(boards.ptyPath());
  expectBanner(host);
  host.send({HM_CMD_SET_JOINT, 3, 120, HM_CMD_SET_JOINT, 7, 0});
  const Status s = queryStatus(host);
  std::array<int, 8> angles = kCentred;
  angles[3] = 120;
  angles[7] = 0;
  for (int c = 0; c < 8; ++c) EXPECT_EQ(s.angles[c], angles[c]);
  waitFrames(boards);
  expectPulses(boards, 0, angles);
}

TEST(EmulatedBoard, ToggleLed) {
  EmulatedBoards boards({kMaster}, fast());
  Host host(boards.ptyPath());
  expectBanner(host);
  host.send({HM_CMD_TOGGLE_LED});
  EXPECT_EQ(queryStatus(host).led, 1);
  EXPECT_TRUE(boards.led(0));
  host.send({HM_CMD_TOGGLE_LED});
  EXPECT_EQ(queryStatus(host).led, 0);
  EXPECT_FALSE(boards.led(0));
}

TEST(EmulatedBoard, FlowControlKeepsEveryByteOfALongBurst) {
  EmulatedBoards boards({kMaster}, fast());
  Host host(boards.ptyPath());
  expectBanner(host);
  host.send(Bytes(301, HM_CMD_TOGGLE_LED));  // far more than simavr's 64-byte UART FIFO
  const Status s = queryStatus(host);
  EXPECT_EQ(s.led, 1);
  EXPECT_TRUE(boards.led(0));
  EXPECT_EQ(boards.bytesReceived(), 302u);
}

TEST(EmulatedBoard, RelayWithoutSecondBoardAnswersNoSlave) {
  EmulatedBoards boards({kMaster}, fast());
  Host host(boards.ptyPath());
  expectBanner(host);
  host.send({HM_CMD_RELAY, 1, HM_CMD_STATUS});
  const Bytes answer = host.read(1 + HM_STATUS_LENGTH);
  ASSERT_EQ(answer.size(), static_cast<std::size_t>(1 + HM_STATUS_LENGTH));
  EXPECT_EQ(answer[0], HM_CMD_RELAY);
  EXPECT_EQ(answer[1], 0);                          // 0: no slave
  EXPECT_EQ(queryStatus(host).tag, HM_CMD_STATUS);  // and the master goes on
}

TEST(EmulatedBoard, GarbageLeavesTheBoardResponsive) {
  EmulatedBoards boards({kMaster}, fast());
  Host host(boards.ptyPath());
  expectBanner(host);

  std::mt19937 random(20140707);
  Bytes garbage(400);
  for (auto& b : garbage) b = static_cast<uint8_t>(random());
  host.send(garbage);
  EXPECT_TRUE(boards.waitForBytesReceived(garbage.size(), 10s));
  EXPECT_EQ(boards.bytesReceived(), garbage.size());
  boards.waitForSimulatedTime(boards.simulatedSeconds() + 0.1);  // the UART FIFO, the 20 ms timeouts
  host.drain();  // answers to the status queries and relays among the garbage
  const Status before = queryStatus(host);

  host.send({HM_CMD_SET_JOINT, 9, 10});   // joint 9 does not exist
  host.send({HM_CMD_SET_JOINT, 0, 200});  // angle beyond 180
  host.send({HM_CMD_SET_ALL, 10, 20, 30, 40, 200, 60, 70, 80});
  host.send({HM_CMD_SET_JOINT, 1});                               // cut off
  boards.waitForSimulatedTime(boards.simulatedSeconds() + 0.05);  // past the 20 ms command timeout
  const Status after = queryStatus(host);
  EXPECT_EQ(after.rejected, (before.rejected + 3) % 256);
  EXPECT_EQ(after.timeouts, (before.timeouts + 1) % 256);
  EXPECT_EQ(after.angles, before.angles);  // nothing of the refused commands was applied

  host.send({HM_CMD_SET_JOINT, 2, 33});  // and it still obeys
  EXPECT_EQ(queryStatus(host).angles[2], 33);
}

TEST(EmulatedBoard, UnplugLooksLikeAPulledCable) {
  EmulatedBoards boards({kMaster}, fast());
  Host host(boards.ptyPath());
  expectBanner(host);
  boards.unplug();
  pollfd p{host.fd(), POLLIN, 0};
  ASSERT_GE(::poll(&p, 1, 0), 1) << "unplug() returned but the host sees nothing yet";
  bool gone = (p.revents & (POLLHUP | POLLERR)) != 0;
  if (!gone && (p.revents & POLLIN)) {
    uint8_t byte = 0;
    const ssize_t n = ::read(host.fd(), &byte, 1);
    gone = n == 0 || (n < 0 && errno == EIO);
  }
  EXPECT_TRUE(gone) << "revents " << p.revents;
  boards.waitForSimulatedTime(1e9);  // returns: the boards are stopped
}

TEST(EmulatedBoard, ReopeningResetsTheBoardLikeDtr) {
  EmulatedBoards boards({kMaster}, fast());
  {
    Host host(boards.ptyPath());
    expectBanner(host);
    host.send({HM_CMD_SET_JOINT, 0, 10, HM_CMD_TOGGLE_LED});
    EXPECT_EQ(queryStatus(host).angles[0], 10);
  }
  ASSERT_TRUE(boards.waitUntilHeldForHost(10s)) << "the boards did not notice the host closing the port";
  Host host(boards.ptyPath());
  expectBanner(host);
  const Status s = queryStatus(host);
  EXPECT_EQ(s.angles[0], 90);
  EXPECT_EQ(s.led, 0);
}

// Paced, the boards' clock never runs ahead of the wall clock (unpaced it runs ~50x faster). How
// far behind it falls depends on the machine's load, so that is not asserted.
TEST(EmulatedBoard, RealtimePacesToTheWallClock) {
  EmulatedBoards boards({kMaster});
  const auto opened = std::chrono::steady_clock::now();  // the boards boot after this
  Host host(boards.ptyPath());
  expectBanner(host);
  boards.waitForSimulatedTime(0.3);
  const double sim = boards.simulatedSeconds();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - opened).count();
  EXPECT_GE(sim, 0.3);
  EXPECT_LE(sim, wall + 0.005);
}

TEST(EmulatedBoard, BadFirmwareIsAClearError) {
  try {
    EmulatedBoards boards({"/nonexistent/master.elf"});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/master.elf"), std::string::npos) << e.what();
  }
  const std::string junk = ::testing::TempDir() + "board_test_junk.elf";
  std::ofstream(junk) << "this is not an ELF file\n";
  EXPECT_THROW(EmulatedBoards({junk}), std::runtime_error);
  std::remove(junk.c_str());
  EXPECT_THROW(EmulatedBoards({}), std::runtime_error);
  EXPECT_THROW(EmulatedBoards({kMaster, kSlave, kSlave}), std::runtime_error);
}

TEST(EmulatedBoard, AFirmwareThatStopsIsANoteNotAPrint) {
  // A program that sleeps with interrupts off: the core can never wake again.
  const std::string dir = ::testing::TempDir() + "board_test_stop";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/stop.c") << "#include <avr/interrupt.h>\n#include <avr/sleep.h>\n"
                                    "int main(void) { cli(); sleep_enable(); sleep_cpu(); return 0; }\n";
  const std::string elf = dir + "/stop.elf";
  ASSERT_EQ(std::system(("avr-gcc -mmcu=atmega328p -Os -o " + elf + " " + dir + "/stop.c").c_str()), 0);
  EmulatedBoards boards({elf}, fast());
  EXPECT_TRUE(boards.takeNotes().empty());  // held in reset until a host opens the port
  Host host(boards.ptyPath());
  ASSERT_TRUE(boards.waitUntilStopped(std::chrono::seconds(10)));
  const Diagnostics notes = boards.takeNotes();
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].message.find("emulated board 0: the firmware stopped (sleep with interrupts off?) at pc 0x"),
            std::string::npos)
      << notes[0].message;
  EXPECT_TRUE(boards.takeNotes().empty());  // taken once
  std::filesystem::remove_all(dir);
}

TEST(TwoBoards, RelayedSetAllDrivesTheSlavesServos) {
  EmulatedBoards boards({kMaster, kSlave}, fast());
  EXPECT_EQ(boards.boards(), 2);
  Host host(boards.ptyPath());
  expectBanner(host);
  const std::array<int, 8> angles = {180, 0, 30, 60, 90, 120, 150, 7};
  Bytes command = {HM_CMD_RELAY, 9, HM_CMD_SET_ALL};
  for (int a : angles) command.push_back(static_cast<uint8_t>(a));
  host.send(command);
  settleSlave(host, boards);
  const Status s = querySlaveStatus(host);
  EXPECT_EQ(s.tag, HM_CMD_STATUS);
  for (int c = 0; c < 8; ++c) EXPECT_EQ(s.angles[c], angles[c]);
  EXPECT_EQ(s.rejected, 0);
  EXPECT_EQ(s.timeouts, 0);
  waitFrames(boards);
  expectPulses(boards, 1, angles);
  expectPulses(boards, 0, kCentred);  // the master's own servos did not move
  const Status master = queryStatus(host);
  for (int c = 0; c < 8; ++c) EXPECT_EQ(master.angles[c], 90);
}

TEST(TwoBoards, RelayedStatusIsTheSlaves) {
  EmulatedBoards boards({kMaster, kSlave}, fast());
  Host host(boards.ptyPath());
  expectBanner(host);
  Status s = querySlaveStatus(host);
  EXPECT_EQ(s.tag, HM_CMD_STATUS);
  for (int c = 0; c < 8; ++c) EXPECT_EQ(s.angles[c], 90);
  EXPECT_EQ(s.led, 0);

  host.send({HM_CMD_RELAY, 1, HM_CMD_TOGGLE_LED, HM_CMD_RELAY, 3, HM_CMD_SET_JOINT, 9, 0});  // 1 refused
  settleSlave(host, boards);
  s = querySlaveStatus(host);
  EXPECT_EQ(s.led, 1);
  EXPECT_EQ(s.rejected, 1);
  EXPECT_TRUE(boards.led(1));
  EXPECT_FALSE(boards.led(0));
  EXPECT_EQ(queryStatus(host).led, 0);
}

TEST(TwoBoards, LongestRelayArrivesWhole) {
  EmulatedBoards boards({kMaster, kSlave}, fast());
  Host host(boards.ptyPath());
  expectBanner(host);
  // 16 bytes, the most one relay carries: five set-joints and a LED toggle.
  Bytes command = {HM_CMD_RELAY, HM_RELAY_MAX};
  for (int j = 0; j < 5; ++j) {
    command.push_back(HM_CMD_SET_JOINT);
    command.push_back(static_cast<uint8_t>(j));
    command.push_back(static_cast<uint8_t>(10 * j + 5));
  }
  command.push_back(HM_CMD_TOGGLE_LED);
  host.send(command);
  settleSlave(host, boards);
  const Status s = querySlaveStatus(host);
  std::array<int, 8> angles = kCentred;
  for (int j = 0; j < 5; ++j) angles[j] = 10 * j + 5;
  for (int c = 0; c < 8; ++c) EXPECT_EQ(s.angles[c], angles[c]);
  EXPECT_EQ(s.led, 1);
  EXPECT_EQ(s.rejected, 0);
  waitFrames(boards);
  expectPulses(boards, 1, angles);
}

TEST(TwoBoards, StreamOfFramesForSixteenJoints) {
  EmulatedBoards boards({kMaster, kSlave}, fast());
  Host host(boards.ptyPath());
  expectBanner(host);
  // What the serial backend sends each update: both boards' angles, back to back.
  std::array<int, 8> first{}, second{};
  for (int frame = 0; frame < 20; ++frame) {
    Bytes bytes = {HM_CMD_SET_ALL};
    for (int c = 0; c < 8; ++c) bytes.push_back(static_cast<uint8_t>(first[c] = (frame * 7 + c * 20) % 181));
    bytes.insert(bytes.end(), {HM_CMD_RELAY, 9, HM_CMD_SET_ALL});
    for (int c = 0; c < 8; ++c) bytes.push_back(static_cast<uint8_t>(second[c] = (frame * 11 + c * 15) % 181));
    host.send(bytes);
  }
  settleSlave(host, boards);
  const Status slave = querySlaveStatus(host);
  for (int c = 0; c < 8; ++c) EXPECT_EQ(slave.angles[c], second[c]);
  EXPECT_EQ(slave.rejected, 0);
  EXPECT_EQ(slave.timeouts, 0);
  const Status master = queryStatus(host);
  for (int c = 0; c < 8; ++c) EXPECT_EQ(master.angles[c], first[c]);
  waitFrames(boards);
  expectPulses(boards, 0, first);
  expectPulses(boards, 1, second);
}

// Regression (a race found with this emulator, fixed in slave/main.c): the slave used to snapshot its
// status in its main loop when it parsed the relayed 0x53, while the master starts the I2C read right
// after relaying it, so the answer could be the previous snapshot or a mix. The slave now holds SCL
// at SLA+R until its main loop has run every received command.
TEST(TwoBoards, RelayedStatusRightAfterARelayedCommandIsCurrent) {
  EmulatedBoards boards({kMaster, kSlave}, fast());
  Host host(boards.ptyPath());
  expectBanner(host);
  const std::array<int, 8> angles = {180, 0, 30, 60, 90, 120, 150, 7};
  Bytes command = {HM_CMD_RELAY, 9, HM_CMD_SET_ALL};
  for (int a : angles) command.push_back(static_cast<uint8_t>(a));
  command.insert(command.end(), {HM_CMD_RELAY, 1, HM_CMD_STATUS});  // as SerialBackend::status() may
  host.send(command);
  const Bytes answer = host.read(1 + HM_STATUS_LENGTH);
  const Status s = parseStatus(answer, 1);
  for (int c = 0; c < 8; ++c) EXPECT_EQ(s.angles[c], angles[c]) << "channel " << c;
}

}  // namespace
}  // namespace hormodular
