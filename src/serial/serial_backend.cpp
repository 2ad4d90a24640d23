// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/serial/serial_backend.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <thread>

#include "hormodular/error.hpp"
#include "hormodular/serial/wire.hpp"
#include "protocol.h"

namespace hormodular {

namespace {
std::string systemError(const std::string& device, const std::string& what) {
  return device + ": " + what + ": " + std::strerror(errno);
}
}  // namespace

SerialPort::SerialPort(const std::string& device) : device_(device) {
  fd_ = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw Error(systemError(device, "cannot open the serial port"));
  termios tty{};
  if (::tcgetattr(fd_, &tty) != 0) {
    const std::string message = systemError(device, "not a serial port");
    ::close(fd_);
    throw Error(message);
  }
  ::cfmakeraw(&tty);
  ::cfsetispeed(&tty, B57600);
  ::cfsetospeed(&tty, B57600);
  tty.c_cflag |= CLOCAL | CREAD;
  tty.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  if (::tcsetattr(fd_, TCSANOW, &tty) != 0) {
    const std::string message = systemError(device, "cannot set 57600 8N1");
    ::close(fd_);
    throw Error(message);
  }
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

void SerialPort::checkConnected() {
  pollfd p{fd_, POLLOUT, 0};
  if (::poll(&p, 1, 0) < 0) throw Error(systemError(device_, "poll"));
  if (p.revents & (POLLHUP | POLLERR | POLLNVAL))
    throw Error(device_ + ": the serial port went away (cable pulled or board reset?)");
}

void SerialPort::write(const std::vector<std::uint8_t>& bytes) {
  size_t done = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) {
      if (errno == EIO || errno == ENXIO) throw Error(device_ + ": the serial port went away (cable pulled?)");
      throw Error(systemError(device_, "write failed"));
    }
    checkConnected();
    if (std::chrono::steady_clock::now() > deadline) throw Error(device_ + ": the board stopped taking bytes");
    pollfd p{fd_, POLLOUT, 0};
    ::poll(&p, 1, 10);
  }
}

std::vector<std::uint8_t> SerialPort::read(std::size_t max, std::chrono::milliseconds timeout) {
  std::vector<std::uint8_t> out(max);
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (ready < 0) throw Error(systemError(device_, "poll"));
  if (ready == 0) return {};
  if ((p.revents & POLLIN) == 0 && (p.revents & (POLLHUP | POLLERR)))
    throw Error(device_ + ": the serial port went away (cable pulled?)");
  const ssize_t n = ::read(fd_, out.data(), max);
  if (n < 0) {
    if (errno == EAGAIN || errno == EINTR) return {};
    if (errno == EIO) throw Error(device_ + ": the serial port went away (cable pulled?)");
    throw Error(systemError(device_, "read failed"));
  }
  if (n == 0) throw Error(device_ + ": the serial port went away (cable pulled?)");
  out.resize(static_cast<size_t>(n));
  return out;
}

SerialBackend::SerialBackend(const std::string& device, int joints, SerialOptions options)
    : port_(device), joints_(joints), options_(options), targets_(static_cast<size_t>(joints), 0.0) {
  if (joints < 1 || joints > wire::kMaxJoints)
    throw Error("the serial link drives 1.." + std::to_string(wire::kMaxJoints) + " joints, not " +
                std::to_string(joints));
  // The board says "Ok!" when it starts; anything else before it is reported.
  const std::string banner = HM_BANNER;
  std::string seen;
  const auto deadline = std::chrono::steady_clock::now() + options_.bootTimeout;
  while (seen.find(banner) == std::string::npos) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0)
      throw Error(device + ": no \"Ok!\" from the board within " + std::to_string(options_.bootTimeout.count()) +
                  " ms (is the firmware flashed, the baud rate 57600, the right port?)" +
                  (seen.empty() ? "" : " — it sent " + std::to_string(seen.size()) + " other bytes"));
    for (auto b : port_.read(64, left)) seen.push_back(static_cast<char>(b));
  }
  unexpected_ = static_cast<long>(seen.size() - banner.size());
  // Joints 8-15 go through the master to the second board: it must be there, or they never move.
  if (joints_ > wire::kServosPerBoard) {
    if (!secondBoardAnswers())
      throw Error(device + ": the robot has " + std::to_string(joints_) + " joints, but no second board answers the " +
                  "master (joints 8-15 are driven by a second board on its I2C bus; one board drives 8)");
  }
}

void SerialBackend::setJointTargets(std::span<const double> degrees) {
  if (static_cast<int>(degrees.size()) != joints_)
    throw Error("expected " + std::to_string(joints_) + " joint targets, got " + std::to_string(degrees.size()));
  targets_.assign(degrees.begin(), degrees.end());
}

void SerialBackend::drainUnexpected() {
  for (;;) {
    const auto bytes = port_.read(256, std::chrono::milliseconds(0));
    if (bytes.empty()) return;
    unexpected_ += static_cast<long>(bytes.size());
  }
}

void SerialBackend::advance(double seconds) {
  const long periods = std::lround(seconds / options_.updatePeriod);
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.updatePeriod));
  if (!started_) {
    next_ = std::chrono::steady_clock::now();
    started_ = true;
  }
  for (long k = 0; k < periods; ++k) {
    port_.checkConnected();
    const auto bytes = wire::frame(targets_);
    write(bytes);
    ++frames_;
    bytes_ += static_cast<long>(bytes.size());
    drainUnexpected();
    next_ += period;
    std::this_thread::sleep_until(next_);
    time_ += options_.updatePeriod;
  }
}

void SerialBackend::write(const std::vector<std::uint8_t>& bytes) {
  port_.write(bytes);
  written_ += static_cast<long>(bytes.size());
}

void SerialBackend::toggleLed() {
  write({HM_CMD_TOGGLE_LED});
  ++bytes_;
}

bool SerialBackend::secondBoardAnswers() {
  try {
    status(true);
    return true;
  } catch (const Error&) {
    return false;
  }
}

SerialBackend::Status SerialBackend::status(bool secondBoard) {
  drainUnexpected();
  if (secondBoard)
    write({HM_CMD_RELAY, 1, HM_CMD_STATUS});
  else
    write({HM_CMD_STATUS});
  const size_t want = HM_STATUS_LENGTH + (secondBoard ? 1 : 0);
  std::vector<std::uint8_t> answer;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(1000);
  while (answer.size() < want && std::chrono::steady_clock::now() < deadline) {
    const auto bytes = port_.read(want - answer.size(), std::chrono::milliseconds(50));
    answer.insert(answer.end(), bytes.begin(), bytes.end());
  }
  const size_t at = secondBoard ? 1 : 0;
  if (secondBoard && answer.size() == want && answer[0] == HM_CMD_RELAY && answer[1] == 0)
    throw Error(port_.device() + ": no second board answers the master on its I2C bus");
  if (answer.size() < want || (secondBoard && answer[0] != HM_CMD_RELAY) || answer[at] != HM_CMD_STATUS)
    throw Error(port_.device() + ": no valid status answer from the " + (secondBoard ? "second" : "first") + " board");
  Status s;
  for (int i = 0; i < 8; ++i) s.angles[static_cast<size_t>(i)] = answer[at + 1 + static_cast<size_t>(i)];
  s.led = answer[at + 9] != 0;
  s.rejected = answer[at + 10];
  s.timeouts = answer[at + 11];
  return s;
}

double chooseUpdatePeriod(double requested, int joints, double communicationPeriod, bool* increased) {
  const double minimum = std::max(requested, wire::frameSeconds(joints));
  // The largest whole number of updates per communication period that still fits.
  long perComm = static_cast<long>(std::floor(communicationPeriod / minimum + 1e-9));
  if (perComm < 1) perComm = 1;
  const double period = communicationPeriod / static_cast<double>(perComm);
  if (increased) *increased = period > requested * (1 + 1e-9);
  return period;
}

}  // namespace hormodular
