// SPDX-License-Identifier: GPL-3.0-or-later
// The serial backend against a board played by the test on a pseudo-terminal: no emulator needed.
#include "hormodular/serial/serial_backend.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "hormodular/error.hpp"
#include "hormodular/serial/wire.hpp"

namespace hormodular {
namespace {

// The board's end of a pty. The test writes what the board would send.
class ScriptedBoard {
 public:
  ScriptedBoard() {
    char name[256] = "";
    if (::openpty(&board_, &port_, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    path_ = name;
    termios tio{};
    ::tcgetattr(port_, &tio);
    ::cfmakeraw(&tio);  // no echo, no line buffering before the backend sets the port up itself
    ::tcsetattr(port_, TCSANOW, &tio);
  }
  ~ScriptedBoard() {
    ::close(board_);
    ::close(port_);
  }
  ScriptedBoard(const ScriptedBoard&) = delete;
  ScriptedBoard& operator=(const ScriptedBoard&) = delete;

  const std::string& path() const { return path_; }
  // Sends bytes to the host and returns once the host's end can read them.
  void send(const std::string& bytes) {
    ASSERT_EQ(::write(board_, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
    pollfd p{port_, POLLIN, 0};
    ASSERT_EQ(::poll(&p, 1, 5000), 1) << "the bytes never reached the port";
  }
  // What the host sent so far.
  std::vector<std::uint8_t> received() {
    std::vector<std::uint8_t> out;
    for (;;) {
      pollfd p{board_, POLLIN, 0};
      if (::poll(&p, 1, 0) != 1) return out;
      std::uint8_t buffer[4096];
      const ssize_t n = ::read(board_, buffer, sizeof buffer);
      if (n <= 0) return out;
      out.insert(out.end(), buffer, buffer + n);
    }
  }

 private:
  int board_ = -1,
      port_ = -1;  // the test keeps the port's end open too, so bytes wait for the backend
  std::string path_;
};

// README: `drive` "reports bytes the board sends unasked (ignored, never trusted)".
TEST(SerialBackend, CountsBytesTheBoardSendsUnasked) {
  ScriptedBoard scripted;
  scripted.send("\x01\x53Ok!");  // two bytes of line noise before the banner
  SerialBackend link(scripted.path(), 3);
  EXPECT_EQ(link.unexpectedBytes(), 2);

  const std::vector<double> targets = {-90, 0, 90};
  link.setJointTargets(targets);
  link.advance(0.002);
  EXPECT_EQ(link.unexpectedBytes(), 2);  // nothing more yet
  // A whole status answer nobody asked for: counted, not taken for the board's state.
  scripted.send(std::string("\x53") + std::string(11, '\x07'));
  link.advance(0.002);
  EXPECT_EQ(link.unexpectedBytes(), 2 + 12);
  EXPECT_EQ(link.jointAngles(), targets);
  EXPECT_EQ(link.framesSent(), 2);
  // The frames went out as they should, unaffected.
  auto frame = wire::frame(targets);
  std::vector<std::uint8_t> both = frame;
  both.insert(both.end(), frame.begin(), frame.end());
  EXPECT_EQ(scripted.received(), both);
}

}  // namespace
}  // namespace hormodular
