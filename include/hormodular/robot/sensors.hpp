// SPDX-License-Identifier: GPL-3.0-or-later
// What a controller reads from the robot: per module, its joint angle and its IMU; and its clock.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "hormodular/robot/backend.hpp"
#include "hormodular/topology/orientation.hpp"

namespace hormodular {

// A module's orientation as its IMU gives it: the raw reading rounded to the nearest quarter-turn
// rotation (modules are bolted at right angles), and how far the raw reading was from it.
struct ImuReading {
  Orientation orientation;
  double errorDeg = 0;  // angle between the raw reading and `orientation`
  bool trusted = true;  // errorDeg <= kImuTrustLimitDeg
  bool operator==(const ImuReading&) const = default;
};
// Up to 30° of error the nearest quarter turn is always the true one (and discovery unchanged);
// past 45° it may not be, so a module whose reading is more than 30° off says it cannot trust it.
inline constexpr double kImuTrustLimitDeg = 30.0;

struct ImuSettings {
  double noiseDeg = 0;     // each raw reading is the true orientation turned by up to this much
  std::uint64_t seed = 1;  // the noise is drawn from this seed: same seed, same readings
};

// The IMUs at the start of a run: from the simulated module poses (rounded, with seeded noise), or,
// for a backend without poses (the real robot: the boards have no IMU), from `fileOrientations`.
std::vector<ImuReading> readImu(std::span<const ModulePose> poses, std::span<const Orientation> fileOrientations,
                                const ImuSettings& settings);

// Turns a live reading by the IMU's error (ImuSettings::noiseDeg): gravity's direction by up to
// that many degrees about a random axis, each angular rate by up to that many degrees per second.
void addImuNoise(ModuleMotion& motion, std::uint64_t& state, double noiseDeg);

// Sensor readings of the whole robot, by module index.
struct RobotSensors {
  std::span<const double> jointAnglesDeg;  // measured in simulation, last commanded on the real robot
  std::span<const ImuReading> imu;         // empty when the run has none: controllers use the file's
  std::span<const ModuleMotion> motion;    // live, every control step; empty where the backend has none
};

// The control loop's clock.
struct ControlTick {
  long step = 0;    // control step
  double time = 0;  // s since the start
  double dt = 0;    // s, the control period
};

}  // namespace hormodular
