// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli/sim_options.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>

#include "cli/number_option.hpp"
#include "hormodular/cad/module_catalogue.hpp"

namespace hormodular::cli {

void SimulationCli::addTo(CLI::App* app) {
  const SimulationSettings d;
  auto def = [](double v) { return " (default " + CLI::detail::to_string(v) + ")"; };
  app->add_option("--physics", physics,
                  "Preset the settings start from: default, or round1 (2 ms steps, explicit servo loop, MuJoCo's "
                  "broad phase, as in round 1)")
      ->check(CLI::IsMember(physicsPresetNames()));
  std::string modules;
  for (const auto& name : cad::simulatedModuleNames()) modules += (modules.empty() ? "" : ", ") + name;
  app->add_option("--module", module,
                  "What the robot is built of: thesis (default: the S3003 module's box with the thesis' 25 g halves, "
                  "0.4 N·m, 4.5 rad/s), futaba-s3003 or towerpro-sg90 (the printed modules of module-cad: their "
                  "masses, their servo's datasheet torque and speed). Sets the servo limits; after --settings, before "
                  "--torque-limit and --speed-limit")
      ->check([modules](const std::string& name) {
        const auto names = cad::simulatedModuleNames();
        return std::find(names.begin(), names.end(), name) != names.end()
                   ? std::string()
                   : "unknown module \"" + name + "\" (choose one of: " + modules + ")";
      });
  app->add_option("--settings", settingsFile, "JSON file with simulation settings (flags override it)")
      ->check(CLI::ExistingFile);
  const NumberRule finite = NumberRule::anyFinite();  // the ranges are SimulationSettings::validate()'s
  addNumberOption(app, "--dt", timestep, finite, "Physics timestep in seconds" + def(d.timestep));
  addNumberOption(app, "--friction", friction, finite, "Sliding friction coefficient" + def(d.friction));
  addNumberOption(app, "--torque-limit", torqueLimit, finite, "Servo stall torque, N·m" + def(d.torqueLimit));
  addNumberOption(app, "--speed-limit", speedLimit, finite, "Servo top speed, rad/s" + def(d.speedLimit));
  addNumberOption(app, "--position-gain", positionGain, finite, "Servo position gain, 1/s" + def(d.positionGain));
  addNumberOption(app, "--velocity-gain", velocityGain, finite, "Servo velocity gain, N·m·s/rad" + def(d.velocityGain));
  addNumberOption(app, "--armature", armature, finite, "Servo reflected inertia, kg·m²" + def(d.armature));
  addNumberOption(app, "--contact-time-constant", contactTimeConstant, finite,
                  "Contact softness (MuJoCo solref time constant), s" + def(d.contactTimeConstant));
  addNumberOption(app, "--solver-iterations", solverIterations, NumberRule::wholeBetween(1, 10000),
                  "MuJoCo solver iterations (default " + std::to_string(d.solverIterations) + ")");
}

SimulationSettings SimulationCli::resolve() const {
  const SimulationSettings preset = physicsPreset(physics).value();  // CLI11 checked the name
  SimulationSettings s = settingsFile.empty() ? preset : readSettingsFile(settingsFile, preset);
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

namespace {
double now(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

Stopwatch::Stopwatch() : wallStart_(now(CLOCK_MONOTONIC)), cpuStart_(now(CLOCK_PROCESS_CPUTIME_ID)) {}
double Stopwatch::wallSeconds() const {
  return now(CLOCK_MONOTONIC) - wallStart_;
}
double Stopwatch::cpuSeconds() const {
  return now(CLOCK_PROCESS_CPUTIME_ID) - cpuStart_;
}

double peakMemoryMiB() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      double kib = 0;
      status >> kib;
      return kib / 1024.0;
    }
    status.ignore(1 << 12, '\n');
  }
  return 0;
}

}  // namespace hormodular::cli
