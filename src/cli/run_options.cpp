// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli/run_options.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>

#include "cli/number_option.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/gait/gait_model.hpp"
#include "hormodular/gait/module_rule.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/robot/fitness.hpp"

namespace hormodular::cli {

void addSettingsOptions(CLI::App* app, SettingsRequest& settings, bool manyTerrains) {
  const SimulationSettings d;
  auto def = [](double v) { return " (default " + CLI::detail::to_string(v) + ")"; };
  app->add_option("--physics", settings.physics,
                  "Preset the settings start from: default, or round1 (2 ms steps, explicit servo loop, MuJoCo's "
                  "broad phase, as in round 1)")
      ->check(oneOf(physicsPresetNames()));
  std::string modules;
  for (const auto& name : cad::simulatedModuleNames()) modules += (modules.empty() ? "" : ", ") + name;
  app->add_option("--module", settings.module,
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
  app->add_option("--settings", settings.settingsFile, "JSON file with simulation settings (flags override it)")
      ->check(existingFile());
  const NumberRule finite = NumberRule::anyFinite();  // the ranges are SimulationSettings::validate()'s
  addNumberOption(app, "--dt", settings.timestep, finite, "Physics timestep in seconds" + def(d.timestep));
  addNumberOption(app, "--friction", settings.friction, finite, "Sliding friction coefficient" + def(d.friction));
  addNumberOption(app, "--torque-limit", settings.torqueLimit, finite, "Servo stall torque, N·m" + def(d.torqueLimit));
  addNumberOption(app, "--speed-limit", settings.speedLimit, finite, "Servo top speed, rad/s" + def(d.speedLimit));
  addNumberOption(app, "--position-gain", settings.positionGain, finite,
                  "Servo position gain, 1/s" + def(d.positionGain));
  addNumberOption(app, "--velocity-gain", settings.velocityGain, finite,
                  "Servo velocity gain, N·m·s/rad" + def(d.velocityGain));
  addNumberOption(app, "--armature", settings.armature, finite, "Servo reflected inertia, kg·m²" + def(d.armature));
  addNumberOption(app, "--contact-time-constant", settings.contactTimeConstant, finite,
                  "Contact softness (MuJoCo solref time constant), s" + def(d.contactTimeConstant));
  addNumberOption(app, "--solver-iterations", settings.solverIterations, NumberRule::wholeBetween(1, 10000),
                  "MuJoCo solver iterations (default " + std::to_string(d.solverIterations) + ")");
  auto* terrain = app->add_option("--terrain", settings.terrains,
                                  "The ground (default flat): " + terrainFormsText() +
                                      ", each optionally with ,friction=F (docs/terrain.md)" +
                                      (manyTerrains ? "; give it several times to evolve for all of them" : ""));
  terrain->allow_extra_args(false);
  if (!manyTerrains) terrain->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::Throw);
}

void RunCli::addTo(CLI::App* app, double defaultTime, bool robotRequired) {
  time = defaultTime;
  auto* robotOption = app->add_option("robot", robot, "Robot file (XML)");
  if (robotRequired) robotOption->required();
  app->add_flag("--open-loop", openLoop, "Drive each module's oscillator from --params by module index");
  app->add_option("--params", params,
                  "Genotype file: one \"A O Phi\" line per module, then f (optional with --frequency)")
      ->check(existingFile());
  addNumberOption(app, options::frequency(), frequency);
  app->add_option("--gaits", gaits,
                  "Gait folder: T<configuration>.txt + frequencies.txt (thesis), or index.txt (tree); may be given "
                  "several times (their configurations are merged)")
      ->check(existingFolder())
      ->allow_extra_args(false);
  app->add_option("--protocol", protocol,
                  "Hormone protocol: thesis or tree (default: what the gait folder was made for)");
  app->add_option("--gait-model", gaitModel,
                  "Gait model (default: what the gait folder records, else " + std::string(kDefaultGaitModelName) +
                      "): " + gaitModelsHelp() + "; or " + kRuleSpecHelp + " (tree protocol)");
  addProgramOption(app, firmware);
  app->add_flag("--emulate-modules", emulateModules,
                "Run every module on its own emulated ATmega2560 (simavr, 16 MHz): the module firmware built with "
                "avr-gcc from the gait tables, its UARTs wired as the robot is bolted, its servo pulse driving the "
                "joint (tree protocol; --drift-ppm: each resonator's error)");
  app->add_flag("--no-default-gait", noDefaultGait,
                "Tree protocol: a configuration with no gait table holds still (default: it runs the default gait)");
  addNumberOption(app, options::imuNoise(), imuNoise);
  addNumberOption(app, options::seed(), seed);
  addNumberOption(app, options::time(), time, " (default " + CLI::detail::to_string(defaultTime) + ")");
  addNumberOption(app, options::commPeriod(), commPeriod);
  addNumberOption(app, options::controlPeriod(), controlPeriod);
  addSettingsOptions(app, sim);
}

void RunCli::addSimulateOptionsTo(CLI::App* app) {
  app->add_option("--fitness", fitness, "Also report the run's score in this fitness: " + fitnessHelp());
  app->add_option("--waypoints", waypoints,
                  "A route, one \"x y\" (metres) per line: the report says when the centre reached each, in order")
      ->check(existingFile());
  addNumberOption(app, options::waypointRadius(), waypointRadius);
  app->add_option("--scenario", scenario,
                  "Timed events (detach, attach, fail, loss, clock; docs/hormones.md); tree protocol")
      ->check(existingFile());
  addTransportOptions(app, transport);
  app->add_flag("--threads", transport.threads,
                "Run every module program on its own thread (lock-step; the same results as one thread)");
}

std::string gaitModelsHelp() {
  std::vector<std::string> described;
  for (const auto& model : gaitModels().entries()) {
    std::string text = model->name() + " (" + model->help();
    for (const auto& column : model->extraColumns()) text += "; " + column.name + ": " + column.rule.describe();
    described.push_back(text + ")");
  }
  return namesInWords(described);
}

std::string fitnessHelp() {
  std::vector<std::string> described;
  for (const auto& measure : fitnessMeasures().entries())
    described.push_back(measure->form() + " (" + measure->help() +
                        (measure->unit().empty() ? "" : "; " + measure->unit()) +
                        (measure->lowerIsBetter() ? "; lower is better)" : ")"));
  return namesInWords(described);
}

void addProgramOption(CLI::App* app, bool& firmware) {
  app->add_option_function<std::string>(
         "--program", [&firmware](const std::string& program) { firmware = program == "firmware"; },
         "What every module runs: cpp (the C++ module program, default) or firmware (the module firmware's C, "
         "firmware/module/, built for this computer: tree protocol, sinusoid, cpg or rule:FILE)")
      ->check([](const std::string& program) {
        return program.empty() || program == "cpp" || program == "firmware"
                   ? std::string()  // empty: applyOptionRules() says so
                   : "\"" + program + "\" is not a module program (cpp or firmware)";
      })
      ->multi_option_policy(CLI::MultiOptionPolicy::Throw);
}

void addTransportOptions(CLI::App* app, TransportSettings& transport) {
  addNumberOption(app, options::loss(), transport.loss);
  addNumberOption(app, options::duplicate(), transport.duplicate);
  addNumberOption(app, options::latencyMs(), transport.latencyMs);
  addNumberOption(app, options::driftPpm(), transport.driftPpm);
  app->add_flag("--random-phase", transport.randomPhase,
                "Concurrent mode: every module starts its communication period at a random moment");
}

}  // namespace hormodular::cli
