// SPDX-License-Identifier: GPL-3.0-or-later
// The application layer's requests: what a run, a discovery or a render is asked to do, as typed
// values. The CLI fills them from its flags (src/cli), the Python module from its arguments
// (src/python); neither the requests nor the code that carries them out know CLI11.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/waypoints.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/sim/settings.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular::app {

// How an option is named in messages: "--imu-noise" (the CLI) or "imu_noise" (Python). Every
// request carries the style of its caller, and every message of the application layer names an
// option through spelled() or spelledWith(), never as a literal flag.
enum class OptionStyle { Cli, Python };
// "--protocol" as the style spells it: "protocol" for Python, where an option the Python face
// spells otherwise has its own entry ("--params" is "genotype", "--open-loop" "a genotype").
std::string spelled(const std::string& flag, OptionStyle style);
// An option with its value: "--gaits DIR" (the CLI); "gaits=DIR" or "protocol=\"tree\"" (Python:
// a placeholder in capitals as it is, a word quoted).
std::string spelledWith(const std::string& flag, const std::string& value, OptionStyle style);

// A numeric option of the one option table: its name as the CLI spells it without "--"
// ("imu-noise"), what it must be and what it means. The CLI adds it with this rule and help; a
// request from Python is checked against the same rule and named as Python spells it.
struct NumberOption {
  std::string name;
  NumberRule rule;
  std::string help;

  std::string flag() const { return "--" + name; }
  std::string keyword() const { return spelled(flag(), OptionStyle::Python); }  // "imu_noise"
  std::string named(OptionStyle style) const { return spelled(flag(), style); }
  // Throws Error("<name>: …") when `value` breaks the rule.
  void check(double value, OptionStyle style) const;
};

namespace options {
const NumberOption& time();  // --time: (0, 1e6] s (simulate, render, view, drive)
const NumberOption& commPeriod();
const NumberOption& controlPeriod();
const NumberOption& imuNoise();
const NumberOption& waypointRadius();  // --waypoint-radius: (0, 100] m
const NumberOption& seed();
const NumberOption& frequency();
const NumberOption& loss();
const NumberOption& duplicate();
const NumberOption& latencyMs();
const NumberOption& driftPpm();
const NumberOption& samplePeriod();
const NumberOption& fps();             // render
const NumberOption& strip();           // render
const NumberOption& cameraDistance();  // render, view
}  // namespace options

// The physics settings of a run: a preset, then a settings file, then a module, then each value
// given; or settings already made (Python's Settings).
struct SettingsRequest {
  std::string physics = "default";
  std::optional<std::string> module;  // the settings file's or "thesis" when not given
  std::string settingsFile;
  std::optional<double> timestep, friction, torqueLimit, speedLimit, positionGain, velocityGain, armature,
      contactTimeConstant;
  std::optional<int> solverIterations;
  std::optional<SimulationSettings> given;  // used as they are when set (but for the terrain)
  // Terrain specs (terrain.hpp); none: flat. Evolution takes several; every other run one.
  std::vector<std::string> terrains;
  OptionStyle style = OptionStyle::Cli;  // how the terrain option is named in errors

  // Throws Error for an unknown preset, values out of range, a bad terrain or more than one.
  SimulationSettings resolve() const;
  // The terrains given, parsed (evolution's terrain set), in the order given.
  std::vector<Terrain> parsedTerrains() const;

 private:
  SimulationSettings resolveFlat() const;
};

// A controller of the caller's own for the whole robot (Python's controller= callback).
using ControllerFactory = std::function<std::unique_ptr<RobotController>()>;

// One run of a robot (simulate, render, view, drive).
struct RunRequest {
  std::string robot;    // the robot file
  RobotPtr robotGiven;  // or a robot already loaded (Python's Robot); `robot` is then ignored
  bool openLoop = false;
  std::string params;
  std::string paramsText;           // a genotype's text instead of a params file (Python's arrays)
  std::optional<double> frequency;  // Hz: for params files without a frequency row, or to override it
  std::vector<std::string> gaits;   // gait folders, merged (a scenario's robot may need several)
  double time = 30.0;
  std::optional<double> controlPeriod;
  double commPeriod = kDefaultCommunicationPeriod;
  std::string protocol;   // empty: the one the gait folder was made for
  std::string gaitModel;  // empty: the one the gait folder records (sinusoid without a record)
  bool noDefaultGait = false;
  double imuNoise = 0;  // degrees
  std::uint64_t seed = 1;
  SettingsRequest sim;
  TransportSettings transport;                     // loss, latency, … (seed and period filled in by prepareRun)
  std::string scenario;                            // a scenario file (simulate)
  std::string fitness;                             // a fitness to report the run's score in (simulate); empty: none
  std::string waypoints;                           // a route file (simulate --waypoints): when the centre reached each
  std::optional<std::vector<Waypoint>> route;      // or the route itself (Python's list of (x, y))
  double waypointRadius = kDefaultWaypointRadius;  // m
  ModuleProgramFactory program;                    // every module runs this program instead of the protocol's
  bool firmware = false;         // --program firmware: every module runs the module firmware (host build)
  bool emulateModules = false;   // --emulate-modules: one emulated MCU per module runs the module firmware
  ControllerFactory controller;  // the robot runs this controller instead of the hormones
  OptionStyle style = OptionStyle::Cli;
};

// The hormone protocol alone, without physics (discover).
struct DiscoverRequest {
  std::string robot;
  RobotPtr robotGiven;
  std::string protocol;
  std::string gaits;
  std::string gaitModel;  // --gait-model: rule:FILE gives every module its parameters from the rule
  TransportSettings transport;
  std::uint64_t seed = 1;
  bool threads = false;
  ModuleProgramFactory program;
  bool firmware = false;        // --program firmware
  bool emulateModules = false;  // --emulate-modules: the module firmware on one emulated MCU per module
  OptionStyle style = OptionStyle::Cli;
};

// The robot of a request: the one given, else the file loaded (its notes go to `notes`).
LoadedRobot loadRequestedRobot(const std::string& file, const RobotPtr& given);

}  // namespace hormodular::app
