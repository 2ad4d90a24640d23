// SPDX-License-Identifier: GPL-3.0-or-later
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "hormodular/error.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/robot/sensors.hpp"

namespace hormodular {

namespace {

using Matrix = std::array<std::array<double, 3>, 3>;

Matrix fromQuaternion(const std::array<double, 4>& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
           {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
           {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}}};
}

Matrix product(const Matrix& a, const Matrix& b) {
  Matrix r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
  return r;
}

// splitmix64: a small, fast generator whose whole state is one number (the control loop keeps it).
double nextUnit(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}

// A uniform draw in [0, 1) from the generator's bits: std::uniform_real_distribution differs
// between standard libraries, the generator does not.
double unit(std::mt19937_64& random) {
  return static_cast<double>(random() >> 11) * 0x1.0p-53;
}

// A rotation by an angle uniform in [0, maxDeg] about an axis uniform on the sphere.
Matrix noise(std::mt19937_64& random, double maxDeg) {
  const double z = 2 * unit(random) - 1, azimuth = 2 * std::numbers::pi * unit(random);
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  const double axis[3] = {r * std::cos(azimuth), r * std::sin(azimuth), z};
  const double angle = maxDeg * unit(random) * std::numbers::pi / 180;
  const double half = angle / 2;
  return fromQuaternion({std::cos(half), axis[0] * std::sin(half), axis[1] * std::sin(half), axis[2] * std::sin(half)});
}

const std::vector<Rotation>& quarterTurnRotations() {
  static const std::vector<Rotation> all = [] {
    std::vector<Rotation> rotations;
    for (int r = 0; r < 4; ++r)
      for (int p = 0; p < 4; ++p)
        for (int y = 0; y < 4; ++y) {
          const Rotation rotation = Orientation{90 * r, 90 * p, 90 * y}.rotation();
          if (std::find(rotations.begin(), rotations.end(), rotation) == rotations.end()) rotations.push_back(rotation);
        }
    return rotations;
  }();
  return all;
}

// The nearest quarter-turn rotation: the one whose trace with the reading is largest.
ImuReading round(const Matrix& raw) {
  const Rotation* best = nullptr;
  double bestTrace = -4;
  for (const Rotation& candidate : quarterTurnRotations()) {
    double trace = 0;
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) trace += candidate.m[k][i] * raw[k][i];
    if (trace > bestTrace) {
      bestTrace = trace;
      best = &candidate;
    }
  }
  ImuReading reading;
  reading.orientation = orientationOf(*best);
  reading.errorDeg = std::acos(std::clamp((bestTrace - 1) / 2, -1.0, 1.0)) * 180 / std::numbers::pi;
  reading.trusted = reading.errorDeg <= kImuTrustLimitDeg;
  return reading;
}

}  // namespace

void addImuNoise(ModuleMotion& motion, std::uint64_t& state, double noiseDeg) {
  const double z = 2 * nextUnit(state) - 1, azimuth = 2 * std::numbers::pi * nextUnit(state);
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  const double axis[3] = {r * std::cos(azimuth), r * std::sin(azimuth), z};
  const double angle = noiseDeg * nextUnit(state) * std::numbers::pi / 180;
  // Rodrigues: v cos θ + (k × v) sin θ + k (k · v)(1 − cos θ)
  const auto& v = motion.gravity;
  const double dot = axis[0] * v[0] + axis[1] * v[1] + axis[2] * v[2];
  const double cross[3] = {axis[1] * v[2] - axis[2] * v[1], axis[2] * v[0] - axis[0] * v[2],
                           axis[0] * v[1] - axis[1] * v[0]};
  std::array<double, 3> turned{};
  for (int i = 0; i < 3; ++i)
    turned[i] = v[i] * std::cos(angle) + cross[i] * std::sin(angle) + axis[i] * dot * (1 - std::cos(angle));
  motion.gravity = turned;
  for (double& rate : motion.angularRateDegS) rate += noiseDeg * (2 * nextUnit(state) - 1);
}

std::vector<ImuReading> readImu(std::span<const ModulePose> poses, std::span<const Orientation> fileOrientations,
                                const ImuSettings& settings) {
  if (!std::isfinite(settings.noiseDeg) || settings.noiseDeg < 0 || settings.noiseDeg > 180)
    throw Error("the IMU noise must be between 0 and 180 degrees, got " + formatNumber(settings.noiseDeg));
  std::vector<ImuReading> readings;
  if (poses.empty()) {
    for (const Orientation& o : fileOrientations) readings.push_back({o, 0, true});
    return readings;
  }
  std::mt19937_64 random(settings.seed);
  for (const ModulePose& pose : poses) {
    Matrix raw = fromQuaternion(pose.quaternion);
    if (settings.noiseDeg > 0) raw = product(raw, noise(random, settings.noiseDeg));
    readings.push_back(round(raw));
  }
  return readings;
}

}  // namespace hormodular
