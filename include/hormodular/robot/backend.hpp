// SPDX-License-Identifier: GPL-3.0-or-later
// The one interface every robot backend implements: the MuJoCo simulation, the serial link to the
// real board. Controllers and runners only talk to this.
#pragma once

#include <algorithm>
#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hormodular/robot/timing.hpp"

namespace hormodular {

struct ModulePose {
  std::array<double, 3> position{};              // m, world frame (centre of the module's body half frame)
  std::array<double, 4> quaternion{1, 0, 0, 0};  // w x y z
};

// What a module's own sensors measure now, in the module's frame (its body half): the joint's
// speed, gravity's direction (a unit vector, what an accelerometer at rest reads, negated) and the
// angular rate (a gyroscope).
struct ModuleMotion {
  double jointVelocityDegS = 0;
  std::array<double, 3> gravity{0, 0, -1};
  std::array<double, 3> angularRateDegS{0, 0, 0};
};

// What the robot spent and how it turned since the start (docs/tasks.md): the servos' mechanical
// work Σ|τ·ω|·dt over every physics step (J), the robot's mass (kg), and the net turn of the root
// module about the vertical, counterclockwise seen from above and unwrapped (rad: two turns are 4π).
struct RobotWork {
  double energy = 0;
  double mass = 0;
  double yaw = 0;
};

class RobotBackend {
 public:
  virtual ~RobotBackend() = default;

  virtual int jointCount() const = 0;
  // Joint targets in degrees, one per module index, in [-90, 90].
  virtual void setJointTargets(std::span<const double> degrees) = 0;
  // Runs for `seconds` with the current targets.
  virtual void advance(double seconds) = 0;
  // Time since start, seconds.
  virtual double time() const = 0;
  // The backend's own step, s: the control period a run takes unless it asks for another (MuJoCo's
  // timestep, the board's update period).
  virtual double stepPeriod() const { return kDefaultStepPeriod; }
  // Joint angles in degrees: measured in simulation, last commanded on the real robot.
  virtual std::vector<double> jointAngles() const = 0;
  // The same into `degrees` (one per joint), without allocating where the backend can.
  virtual void readJointAngles(std::span<double> degrees) const {
    const auto angles = jointAngles();
    std::copy(angles.begin(), angles.end(), degrees.begin());
  }
  // Module poses; empty when the backend cannot know them.
  virtual std::vector<ModulePose> modulePoses() const = 0;
  // Every module's motion into `motion` (one per module); false when the backend cannot measure
  // it (the real robot's boards have no IMU).
  virtual bool readMotion(std::span<ModuleMotion> motion) const {
    (void)motion;
    return false;
  }
  // Horizontal straight-line distance of the robot's centre from where it started, in metres;
  // nullopt when the backend cannot measure it (the real robot).
  virtual std::optional<double> distanceTravelled() const = 0;
  // Height gained by the robot's centre since the start, in metres (climbing a slope or a stair);
  // nullopt when the backend cannot measure it.
  virtual std::optional<double> heightGained() const { return std::nullopt; }
  // Where the robot's centre started and where it is (m, world); nullopt when it cannot be measured.
  virtual std::optional<std::array<std::array<double, 3>, 2>> centreStartAndNow() const { return std::nullopt; }
  // Energy, mass and turn since the start; nullopt when the backend cannot measure them.
  virtual std::optional<RobotWork> work() const { return std::nullopt; }
  // Why distanceTravelled() is nullopt, for people.
  virtual std::string distanceUnavailableReason() const { return {}; }
};

}  // namespace hormodular
