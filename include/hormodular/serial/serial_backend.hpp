// SPDX-License-Identifier: GPL-3.0-or-later
// The real robot behind the robot interface: joint angles streamed to the control board.
#pragma once

#include <array>
#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include "hormodular/robot/backend.hpp"

namespace hormodular {

// A serial port at 57600 8N1, raw. Errors name the device.
class SerialPort {
 public:
  explicit SerialPort(const std::string& device);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  void write(const std::vector<std::uint8_t>& bytes);
  // Bytes available now (or within `timeout`), at most `max`.
  std::vector<std::uint8_t> read(std::size_t max, std::chrono::milliseconds timeout);
  // Throws Error when the other end is gone (cable pulled).
  void checkConnected();
  const std::string& device() const { return device_; }

 private:
  std::string device_;
  int fd_ = -1;
};

struct SerialOptions {
  double updatePeriod = 0.002;                  // s between frames
  std::chrono::milliseconds bootTimeout{3000};  // waiting for "Ok!"
};

class SerialBackend final : public RobotBackend {
 public:
  // Opens the port and waits for the board's "Ok!" (clear error on a timeout or on other bytes). For
  // more than 8 joints, asks the master for the second board and refuses to go on without it.
  SerialBackend(const std::string& device, int joints, SerialOptions options = {});

  int jointCount() const override { return joints_; }
  void setJointTargets(std::span<const double> degrees) override;
  // Sends one frame per update period, paced by the wall clock, for `seconds`.
  void advance(double seconds) override;
  double time() const override { return time_; }
  double stepPeriod() const override { return options_.updatePeriod; }
  std::vector<double> jointAngles() const override { return targets_; }  // last commanded
  std::vector<ModulePose> modulePoses() const override { return {}; }
  std::optional<double> distanceTravelled() const override { return std::nullopt; }
  std::string distanceUnavailableReason() const override {
    return "the robot cannot measure how far it travelled (no sensor on the board): measure it on the floor";
  }

  void toggleLed();
  // The board's status (command 0x53): 8 angles, LED, rejected and timed-out command counts. Throws
  // Error on no answer (for the second board also when the master says none is on its bus).
  struct Status {
    std::array<std::uint8_t, 8> angles{};
    bool led = false;
    int rejected = 0, timeouts = 0;
  };
  Status status(bool secondBoard = false);
  bool secondBoardAnswers();

  long framesSent() const { return frames_; }
  long bytesSent() const { return bytes_; }       // in frames and LED commands
  long bytesWritten() const { return written_; }  // every byte put on the wire, status queries too
  // Bytes the board sent that nobody asked for: reported, never trusted.
  long unexpectedBytes() const { return unexpected_; }

 private:
  void drainUnexpected();
  void write(const std::vector<std::uint8_t>& bytes);

  SerialPort port_;
  int joints_;
  SerialOptions options_;
  std::vector<double> targets_;
  double time_ = 0;
  long frames_ = 0, bytes_ = 0, written_ = 0, unexpected_ = 0;
  std::chrono::steady_clock::time_point next_;
  bool started_ = false;
};

// The update period actually used: at least `requested` and the time the frame's bytes take at
// 57600 baud, and a whole fraction of `communicationPeriod`. `increased` tells the caller to warn.
double chooseUpdatePeriod(double requested, int joints, double communicationPeriod, bool* increased);

}  // namespace hormodular
