// SPDX-License-Identifier: GPL-3.0-or-later
#include "app/run_request.hpp"

#include <algorithm>
#include <cctype>
#include <map>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/gait/oscillator.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/topology/module_overlap.hpp"
#include "hormodular/viz/render.hpp"

namespace hormodular::app {

std::string spelled(const std::string& flag, OptionStyle style) {
  if (style == OptionStyle::Cli) return flag;
  static const std::map<std::string, std::string> differently{{"--open-loop", "a genotype"},
                                                              {"--params", "genotype"},
                                                              {"--no-default-gait", "default_gait=False"},
                                                              {"--from", "start"}};
  if (const auto it = differently.find(flag); it != differently.end()) return it->second;
  std::string name = flag.substr(flag.rfind('-', 1) == 1 ? 2 : 0);
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

std::string spelledWith(const std::string& flag, const std::string& value, OptionStyle style) {
  if (style == OptionStyle::Cli) return flag + " " + value;
  const bool placeholder =
      std::all_of(value.begin(), value.end(), [](unsigned char c) { return std::isupper(c) || c == '_'; });
  return spelled(flag, style) + "=" + (placeholder ? value : "\"" + value + "\"");
}

void NumberOption::check(double value, OptionStyle style) const {
  checkNumber(value, rule, {}, named(style));
}

namespace options {
const NumberOption& time() {
  static const NumberOption o{"time", NumberRule::positive(1e6, " s"), "Simulated seconds"};
  return o;
}
const NumberOption& commPeriod() {
  static const NumberOption o{
      "comm-period", NumberRule::positive(3600, " s"),
      "t_comm: hormone communication period, s (default " + formatNumber(kDefaultCommunicationPeriod) + ")"};
  return o;
}
const NumberOption& controlPeriod() {
  static const NumberOption o{"control-period", NumberRule::positive(1, " s"),
                              "t_step: oscillator update period, s (default: --dt)"};
  return o;
}
const NumberOption& imuNoise() {
  static const NumberOption o{"imu-noise", NumberRule::between(0, 180, " degrees"),
                              "Simulated IMU error, degrees (each reading turned by up to this much; default 0)"};
  return o;
}
const NumberOption& seed() {
  static const NumberOption o{"seed", NumberRule::wholeBetween(0, 4294967295.0),
                              "Seed of the simulated IMU noise (default 1)"};
  return o;
}
const NumberOption& frequency() {
  static const NumberOption o{
      "frequency", frequencyRule(),
      "Gait frequency for --params, Hz: for the seed's files of \"A O Phi\" rows only, or to override f"};
  return o;
}
const NumberOption& loss() {
  static const NumberOption o{"loss", NumberRule::between(0, 1),
                              "Concurrent mode: probability that a hormone is lost, 0..1 (default 0)"};
  return o;
}
const NumberOption& duplicate() {
  static const NumberOption o{"duplicate", NumberRule::between(0, 1),
                              "Concurrent mode: probability that a hormone arrives twice, 0..1 (default 0)"};
  return o;
}
const NumberOption& latencyMs() {
  static const NumberOption o{
      "latency-ms", NumberRule::between(0, 10000, " ms"),
      "Concurrent mode: mean hormone latency, ms; each takes 0.5 to 1.5 times this (default 0)"};
  return o;
}
const NumberOption& driftPpm() {
  static const NumberOption o{"drift-ppm", NumberRule::between(0, kMaxClockPpm, " ppm"),
                              "Concurrent mode: every module's clock runs fast or slow by up to this, ppm (default 0)"};
  return o;
}
const NumberOption& waypointRadius() {
  static const NumberOption o{"waypoint-radius", NumberRule::positive(100, " m"),
                              "How near the centre must come to a waypoint to reach it, m (default 0.15)"};
  return o;
}
const NumberOption& samplePeriod() {
  static const NumberOption o{"sample-period", NumberRule::positive(3600, " s"),
                              "How often the trajectory is sampled, s"};
  return o;
}
const NumberOption& fps() {
  static const NumberOption o{"fps", NumberRule::between(kMinVideoFps, kMaxVideoFps, " frames per second"),
                              "Frames per second (default 30)"};
  return o;
}
const NumberOption& strip() {
  static const NumberOption o{"strip", NumberRule::wholeBetween(0, 64),
                              "Instead of a video: N frames of the last gait period side by side"};
  return o;
}
const NumberOption& cameraDistance() {
  static const NumberOption o{"camera-distance", NumberRule::positive(100),
                              "Camera distance from the robot's centre, m"};
  return o;
}
}  // namespace options

SimulationSettings SettingsRequest::resolve() const {
  if (terrains.size() > 1)
    throw Error(spelled("--terrain", style) + ": a run walks on one terrain; only evolve takes several");
  SimulationSettings settings = resolveFlat();
  if (!terrains.empty()) settings.terrain = parsedTerrains().front();
  return settings;
}

std::vector<Terrain> SettingsRequest::parsedTerrains() const {
  std::vector<Terrain> parsed;
  for (const auto& spec : terrains) parsed.push_back(parseTerrain(spec, spelled("--terrain", style)));
  return parsed;
}

SimulationSettings SettingsRequest::resolveFlat() const {
  if (given) {
    given->validate();
    return *given;
  }
  const auto preset = physicsPreset(physics);
  if (!preset) {
    std::string names;
    for (const auto& n : physicsPresetNames()) names += (names.empty() ? "" : ", ") + n;
    throw Error(spelled("--physics", style) + ": \"" + physics + "\" is not a preset (" + names + ")");
  }
  SimulationSettings s = settingsFile.empty() ? *preset : readSettingsFile(settingsFile, *preset);
  if (module) s = withModule(s, *module);
  if (timestep) s.timestep = *timestep;
  if (friction) s.friction = *friction;
  if (torqueLimit) s.torqueLimit = *torqueLimit;
  if (speedLimit) s.speedLimit = *speedLimit;
  if (positionGain) s.positionGain = *positionGain;
  if (velocityGain) s.velocityGain = *velocityGain;
  if (armature) s.armature = *armature;
  if (contactTimeConstant) s.contactTimeConstant = *contactTimeConstant;
  if (solverIterations) s.solverIterations = *solverIterations;
  s.validate();
  return s;
}

LoadedRobot loadRequestedRobot(const std::string& file, const RobotPtr& given) {
  if (given) return LoadedRobot{given, {}};
  LoadedRobot loaded = loadRobotFile(file);
  requireModulesApart(*loaded.robot, cad::defaultModule());
  return loaded;
}

}  // namespace hormodular::app
