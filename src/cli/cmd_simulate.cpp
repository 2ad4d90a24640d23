// SPDX-License-Identifier: GPL-3.0-or-later
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/number_option.hpp"
#include "cli/run_setup.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "hormodular/sim/scenario_run.hpp"

namespace hormodular::cli {

namespace {

struct SimulateArgs {
  RunCli run;
  std::string trajectory;
  std::string traceHormones;
  double samplePeriod = 0.01;
  bool json = false;
};

class TrajectoryCsv {
 public:
  explicit TrajectoryCsv(int joints) {
    out_ << "time_s,x_m,y_m,z_m";
    for (int j = 0; j < joints; ++j) out_ << ",joint" << j << "_deg";
    out_ << "\n";
  }
  void add(double t, const MujocoSimulation& sim) {
    const auto c = sim.centre();
    out_ << formatNumber(t) << ',' << formatNumber(c[0]) << ',' << formatNumber(c[1]) << ',' << formatNumber(c[2]);
    for (double a : sim.jointAngles()) out_ << ',' << formatNumber(a);
    out_ << "\n";
  }
  std::string text() const { return out_.str(); }

 private:
  std::ostringstream out_;
};

// Per event: when the modules noticed and settled, what they found and the speed before and after.
void printEvents(const ScenarioOutcome& scenario, const GaitLibrary& gaits, std::ostream& report) {
  report << "\n" << std::left << std::setw(34) << "event" << std::setw(8) << "step" << std::setw(10) << "noticed"
         << std::setw(13) << "rediscovered" << std::setw(48) << "configuration (module)" << "speed before/after cm/s\n";
  for (const EventReport& e : scenario.events) {
    std::string configuration = "-";
    if (e.configuration) {
      configuration = signatureText(*e.configuration);
      const auto name = gaits.robotNames.find(*e.configuration);
      configuration += name != gaits.robotNames.end() ? " " + name->second : e.configurationHasGait ? "" : " no gait";
    }
    configuration += " (" + std::to_string(e.reportedModule) + ") ";
    const auto after = [&e](const std::optional<long>& s) { return s ? "+" + std::to_string(*s - e.step) : std::string("-"); };
    report << std::left << std::setw(34) << e.event.text << std::setw(8) << e.step << std::setw(10) << after(e.noticedStep)
           << std::setw(13) << after(e.rediscoveredStep) << std::setw(48) << configuration << std::fixed
           << std::setprecision(2) << e.speedBeforeCmS << " / " << e.speedAfterCmS << "\n";
  }
  report << "  (noticed, rediscovered: communication steps after the event; modules that held still have no gait\n"
            "   for the configuration they found)\n";
}

void simulate(const SimulateArgs& args) {
  // Outputs are checked before the run, written after it.
  std::optional<OutputFile> trajectoryFile, traceFile;
  if (!args.trajectory.empty()) trajectoryFile.emplace(args.trajectory, true);
  if (!args.traceHormones.empty()) traceFile.emplace(args.traceHormones, true);
  if (trajectoryFile && traceFile && trajectoryFile->isStandardOutput() && traceFile->isStandardOutput())
    throw Error("--trajectory and --trace-hormones cannot both go to standard output");
  // With a file on standard output the report goes to standard error.
  std::ostream& report = (trajectoryFile && trajectoryFile->isStandardOutput()) || (traceFile && traceFile->isStandardOutput())
                             ? std::cerr
                             : std::cout;
  PreparedRun prepared = prepareRun(args.run);
  refuseOutputOverInput(prepared, args.trajectory);
  refuseOutputOverInput(prepared, args.traceHormones);
  const LoadedRobot& loaded = prepared.loaded;
  const RobotDescription& robot = *loaded.robot;
  const SimulationSettings& settings = prepared.settings;
  RunOptions& options = prepared.options;
  RobotController* controller = prepared.controller.get();
  HormoneController* hormones = prepared.hormones;
  const auto& outcome = prepared.outcome;
  std::ostringstream trace;
  if (hormones && !args.traceHormones.empty()) {
    trace << "step,from_module,from_connector,to_module,to_connector,type,payload\n";
    hormones->onDelivery([&trace](const DeliveredHormone& d) {
      trace << d.step << ',' << d.fromModule << ',' << name(d.fromConnector) << ',' << d.toModule << ','
            << name(d.toConnector) << ',' << typeName(d.hormone) << ',' << payloadText(d.hormone) << "\n";
    });
  }

  const auto model = prepared.scenario ? MujocoModel::build(loaded.robot, settings, initialContactCapacity(robot),
                                                           scenarioBolts(*prepared.scenario, robot))
                                       : MujocoModel::build(loaded.robot, settings);
  MujocoSimulation simulation(model);
  std::optional<TrajectoryCsv> trajectory;
  if (!args.trajectory.empty()) {
    trajectory.emplace(simulation.jointCount());
    options.samplePeriod = args.samplePeriod;
    options.sample = [&](double t, const RobotBackend&) { trajectory->add(t, simulation); };
  }
  const Stopwatch clock;
  std::optional<ScenarioOutcome> scenario;
  if (prepared.scenario)
    scenario = runScenario(simulation, *hormones, *prepared.scenario, options, prepared.gaits.get());
  const RunResult result = scenario ? scenario->result : runController(simulation, *controller, options);
  const double wall = clock.wallSeconds(), cpu = clock.cpuSeconds();
  if (trajectory) trajectoryFile->write(trajectory->text());
  if (traceFile) traceFile->write(trace.str());

  const double distance = result.distance.value_or(0);
  const double speedCm = 100.0 * result.speed.value_or(0);
  const bool recognised = !outcome || outcome->configuration.has_value();
  const std::string unrecognised = prepared.unrecognisedMessage();

  if (args.json) {
    nlohmann::ordered_json j;
    j["robot"] = robot.name();
    j["controller"] = hormones ? "hormones" : "open-loop";
    if (hormones) {
      const bool thesis = hormones->protocol() == Protocol::Thesis;
      j["protocol"] = protocolName(hormones->protocol());
      j["configuration_recognised"] = recognised;
      j["configuration"] =
          outcome->configuration ? nlohmann::json(configurationText(hormones->protocol(), *outcome->configuration)) : nlohmann::json();
      if (thesis)
        j["configuration_id"] = outcome->configuration ? nlohmann::json(*outcome->configuration) : nlohmann::json();
      j["configuration_has_gait"] = prepared.configurationHasGait();
      if (!unrecognised.empty()) {
        j["head_module"] = outcome->headModule ? nlohmann::json(*outcome->headModule) : nlohmann::json();
        if (thesis)
          j["head_heard_limbs"] =
              outcome->unrecognisedLegCount ? nlohmann::json(*outcome->unrecognisedLegCount) : nlohmann::json();
        j["message"] = unrecognised;
      }
      const auto steps = hormones->discoverySteps();
      const auto complete = hormones->parametersCompleteTime();
      j["discovery_steps"] = steps ? nlohmann::json(*steps) : nlohmann::json();
      j["discovery_time_s"] = complete ? nlohmann::json(*complete) : nlohmann::json();
      j["comm_period_s"] = options.communicationPeriod;
      j["max_payload_bytes"] = hormones->maxPayloadBytes();
      nlohmann::ordered_json modules = nlohmann::ordered_json::array();
      for (size_t i = 0; i < hormones->moduleCount(); ++i) {
        const ModuleStatus m = hormones->status(i);
        nlohmann::ordered_json module;
        module["index"] = i;
        module["local_id"] = m.localId ? nlohmann::json(m.localId->value()) : nlohmann::json();
        module["role"] = roleName(m.role);
        if (thesis) module["configuration_id"] = m.configuration ? nlohmann::json(*m.configuration) : nlohmann::json();
        module["key"] = m.key ? nlohmann::json(*m.key) : nlohmann::json();
        module["discovered_step"] = m.discoveredStep ? nlohmann::json(*m.discoveredStep) : nlohmann::json();
        if (!m.orientationTrusted) module["orientation_trusted"] = false;
        modules.push_back(module);
      }
      j["modules"] = modules;
      if (hormones->concurrent()) {
        const TransportSettings& t = hormones->transport();
        j["transport"] = {{"loss", t.loss},           {"duplicate", t.duplicate},     {"latency_ms", t.latencyMs},
                          {"drift_ppm", t.driftPpm},  {"random_phase", t.randomPhase}, {"seed", t.seed}};
      }
      if (scenario) {
        nlohmann::ordered_json events = nlohmann::ordered_json::array();
        for (const EventReport& e : scenario->events) {
          nlohmann::ordered_json event;
          event["time"] = e.event.time;
          event["kind"] = kindName(e.event.kind);
          event["event"] = e.event.text;
          event["step"] = e.step;
          event["noticed_step"] = e.noticedStep ? nlohmann::json(*e.noticedStep) : nlohmann::json();
          event["rediscovered_step"] = e.rediscoveredStep ? nlohmann::json(*e.rediscoveredStep) : nlohmann::json();
          event["module"] = e.reportedModule;
          event["configuration"] = e.configuration ? nlohmann::json(signatureText(*e.configuration)) : nlohmann::json();
          const auto name = e.configuration ? prepared.gaits->robotNames.find(*e.configuration) : prepared.gaits->robotNames.end();
          event["configuration_name"] = name != prepared.gaits->robotNames.end() ? nlohmann::json(name->second) : nlohmann::json();
          event["configuration_has_gait"] = e.configurationHasGait;
          event["speed_before_cm_s"] = e.speedBeforeCmS;
          event["speed_after_cm_s"] = e.speedAfterCmS;
          events.push_back(event);
        }
        j["events"] = events;
      }
    }
    j["distance_m"] = distance;
    j["speed_cm_s"] = speedCm;
    j["sim_time_s"] = result.simulatedTime;
    j["steps"] = simulation.stepCount();
    j["dt_s"] = settings.timestep;
    j["control_period_s"] = options.controlPeriod;
    j["wall_time_s"] = wall;
    j["cpu_time_s"] = cpu;
    j["sim_seconds_per_cpu_second"] = cpu > 0 ? result.simulatedTime / cpu : 0.0;
    j["peak_memory_mib"] = peakMemoryMiB();
    report << j.dump(2) << "\n";
    return;
  }
  report << std::fixed;
  if (hormones) {
    report << robot.name() << ", hormone controller (" << protocolName(hormones->protocol())
              << " protocol, t_comm = " << std::setprecision(0) << options.communicationPeriod * 1000 << " ms)\n\n";
    printModuleTable(*hormones, report);
    report << "\n";
    if (!unrecognised.empty()) report << unrecognised << "\n";
    for (size_t i = 0; i < hormones->moduleCount(); ++i)
      if (!hormones->status(i).orientationTrusted)
        report << "  module " << i << " cannot trust its IMU: its reading is more than " << kImuTrustLimitDeg
                  << " degrees from any quarter turn\n";
    const auto steps = hormones->discoverySteps();
    if (const auto complete = hormones->parametersCompleteTime(); steps && complete)
      report << "  discovery    " << *steps << " communication steps (" << std::setprecision(0)
                << static_cast<double>(*steps) * options.communicationPeriod * 1000
                << " ms) after the local IDs; parameters complete at " << std::setprecision(3) << *complete << " s\n";
    if (hormones->concurrent()) report << "  transport    " << transportText(hormones->transport()) << "\n";
    if (hormones->transport().threads)
      report << "  threads      " << hormones->moduleCount() << " module threads\n";
    if (scenario) printEvents(*scenario, *prepared.gaits, report);
  } else {
    report << robot.name() << ", " << prepared.description << "\n";
  }
  report << "  distance     " << std::setprecision(4) << distance << " m\n"
            << "  speed        " << std::setprecision(3) << speedCm << " cm/s\n"
            << "  simulated    " << std::setprecision(3) << result.simulatedTime << " s in " << simulation.stepCount()
            << " steps of " << std::setprecision(2) << settings.timestep * 1000 << " ms\n"
            << "  wall / CPU   " << std::setprecision(3) << wall << " s / " << cpu << " s  (" << std::setprecision(0)
            << (cpu > 0 ? result.simulatedTime / cpu : 0.0) << " simulated s per CPU s)\n";
  if (trajectory) report << "  trajectory   " << args.trajectory << "\n";
  if (!args.traceHormones.empty()) report << "  hormones     " << args.traceHormones << "\n";
}

}  // namespace

void registerSimulateCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("simulate", "Simulate the robot walking in MuJoCo and report distance and speed");
  sub->footer(
      "By default every module runs the hormone controller: it discovers its place and the robot's\n"
      "configuration from its neighbours and picks its parameters from the gait tables (--gaits DIR or\n"
      "the robot file's <gaitTableFolder>). --open-loop --params GENOTYPE sets them by module index.");
  auto args = std::make_shared<SimulateArgs>();
  args->run.addTo(sub);
  sub->add_option("--trajectory", args->trajectory, "Write a CSV: time, centre x y z, every joint angle (- for standard output)");
  addNumberOption(sub, "--sample-period", args->samplePeriod, NumberRule::positive(3600, " s"),
                  "Trajectory sample period, s (default 0.01)");
  sub->add_option("--trace-hormones", args->traceHormones,
                  "Write every delivered hormone as CSV (step, from, to, type, payload; - for standard output)");
  sub->add_option("--scenario", args->run.scenario,
                  "Timed events (detach, attach, fail, loss, clock; README \"Scenarios\"); tree protocol")
      ->check(CLI::ExistingFile);
  addTransportOptions(sub, args->run.transport);
  sub->add_flag("--threads", args->run.transport.threads,
                "Run every module program on its own thread (lock-step; the same results as one thread)");
  sub->add_flag("--json", args->json, "Print one JSON object");
  sub->callback([args] { simulate(*args); });
}

}  // namespace hormodular::cli
