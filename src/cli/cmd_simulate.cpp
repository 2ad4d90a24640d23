// SPDX-License-Identifier: GPL-3.0-or-later
#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/simulation_run.hpp"
#include "cli/commands.hpp"
#include "cli/number_option.hpp"
#include "cli/run_options.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/numbers.hpp"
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

std::string trajectoryCsv(const Trajectory& trajectory) {
  std::ostringstream out;
  out << "time_s,x_m,y_m,z_m";
  const size_t joints = trajectory.jointAngles.empty() ? 0 : trajectory.jointAngles.front().size();
  for (size_t j = 0; j < joints; ++j) out << ",joint" << j << "_deg";
  out << "\n";
  for (size_t i = 0; i < trajectory.time.size(); ++i) {
    const auto& c = trajectory.centre[i];
    out << formatNumber(trajectory.time[i]) << ',' << formatNumber(c[0]) << ',' << formatNumber(c[1]) << ','
        << formatNumber(c[2]);
    for (double a : trajectory.jointAngles[i]) out << ',' << formatNumber(a);
    out << "\n";
  }
  return out.str();
}

// Per event: when the modules noticed and settled, what they found and the speed before and after.
// Every column is as wide as its longest entry (an event line can be long) plus two spaces.
void printEvents(const ScenarioOutcome& scenario, const GaitLibrary& gaits, std::ostream& report) {
  using Row = std::array<std::string, 6>;
  std::vector<Row> rows{
      {"event", "step", "noticed", "rediscovered", "configuration (module)", "speed before/after cm/s"}};
  for (const EventReport& e : scenario.events) {
    std::string configuration = "-";
    if (e.configuration) {
      configuration = signatureText(*e.configuration);
      const auto name = gaits.robotNames.find(*e.configuration);
      configuration += name != gaits.robotNames.end() ? " " + name->second : e.configurationHasGait ? "" : " no gait";
    }
    configuration += " (" + std::to_string(e.reportedModule) + ")";
    const auto after = [&e](const std::optional<long>& s) {
      return s ? "+" + std::to_string(*s - e.step) : std::string("-");
    };
    std::ostringstream speeds;
    speeds << std::fixed << std::setprecision(2) << e.speedBeforeCmS << " / " << e.speedAfterCmS;
    rows.push_back({e.event.text, std::to_string(e.step), after(e.noticedStep), after(e.rediscoveredStep),
                    configuration, speeds.str()});
  }
  Row::size_type columns = rows.front().size();
  std::vector<size_t> width(columns, 0);
  for (const Row& row : rows)
    for (size_t c = 0; c < columns; ++c) width[c] = std::max(width[c], row[c].size() + 2);
  report << "\n";
  for (const Row& row : rows) {
    for (size_t c = 0; c + 1 < columns; ++c) report << std::left << std::setw(static_cast<int>(width[c])) << row[c];
    report << row.back() << "\n";
  }
  report << "  (noticed, rediscovered: communication steps after the event; a part whose configuration has no\n"
            "   table runs the default gait, or holds still with --no-default-gait)\n";
}

// --emulate-modules: what each module's own MCU found, and what the MCUs cost.
void printEmulatedModules(const PreparedRun& run, const SimulationOutcome& outcome, std::ostream& report) {
  const auto statuses = emulatedStatuses(run);
  const auto json = emulatedModulesJson(run, outcome, statuses);
  report << run.loaded.robot->name() << ", " << run.description << " (tree protocol, "
         << (run.gaitModel ? run.gaitModel->name() : kDefaultGaitModelName) << " gait model)\n\n"
         << "  module  local ID  role      key              discovered  gait     MCU cycles\n";
  for (size_t i = 0; i < statuses.size(); ++i) {
    const auto& s = statuses[i];
    const std::string role = !s.localId              ? "-"
                             : s.root                ? "root"
                             : s.usedConnectors == 1 ? "leg"
                             : s.usedConnectors >= 3 ? "shoulder"
                                                     : "limb";
    report << "  " << std::setw(6) << i << "  " << std::setw(8) << (s.localId ? std::to_string(*s.localId) : "-")
           << "  " << std::left << std::setw(8) << role << "  " << std::setw(15)
           << (s.key ? std::to_string(*s.key) : "-") << std::right << "  " << std::setw(10)
           << (s.discoveredStep ? "step " + std::to_string(*s.discoveredStep) : "-") << "  " << std::left
           << std::setw(7) << s.gaitName() << std::right << "  " << run.emulated->emulator().cycles(static_cast<int>(i))
           << "\n";
  }
  const auto differing = emulatedKeysDifferingFromCpp(run, outcome);
  if (outcome.scenario) printEvents(*outcome.scenario, *run.gaits, report);
  report << "\n  keys         "
         << (differing.empty() ? "every module's key and signature are the C++ tree protocol's"
                               : "differ from the C++ tree protocol's in " + modulesText(differing))
         << (outcome.scenario && !outcome.scenario->events.empty() ? " (before the first event)" : "") << "\n";
  if (statuses.front().signature) report << "  signature    " << signatureText(*statuses.front().signature) << "\n";
  report << "  MCUs         ATmega2560 at 16 MHz";
  if (json.contains("flash_bytes"))
    report << ", firmware " << json["flash_bytes"].get<std::size_t>() << " bytes of flash, "
           << json["ram_bytes"].get<std::size_t>() << " of RAM";
  report << "\n  busiest      control step " << json["cycles_per_control_step"].get<std::uint32_t>()
         << " cycles of 320000 (20 ms); communication step "
         << json["cycles_per_communication_step"].get<std::uint32_t>() << " of 1600000 (100 ms)\n"
         << "  rule         its longest evaluation " << json["cycles_per_rule_evaluation"].get<std::uint32_t>()
         << " cycles of 320000 (20 ms), " << json["rule_evaluations"].get<std::uint32_t>()
         << " evaluations in all (one per change of a module's place)\n"
         << "  links        " << json["bytes_sent"].get<std::uint64_t>() << " bytes over the UARTs, "
         << json["frames_dropped"].get<std::uint32_t>() << " frames dropped\n"
         << "  real time    " << std::setprecision(2) << json["realtime_factor"].get<double>()
         << " x (simulated seconds per wall second, physics and MCUs)\n";
}

// --waypoints: each waypoint in order, when the centre reached it or how near it came.
void printWaypoints(const WaypointTracker& tracker, std::ostream& report) {
  const auto& visits = tracker.visits();
  report << "  waypoints    " << tracker.reached() << " of " << visits.size() << " reached within "
         << std::setprecision(2) << tracker.radius() << " m\n";
  for (std::size_t k = 0; k < visits.size(); ++k) {
    const WaypointVisit& v = visits[k];
    std::ostringstream at;
    at << std::fixed << std::setprecision(2) << "(" << v.at.x << ", " << v.at.y << ")";
    report << "    " << std::left << std::setw(4) << k + 1 << std::setw(16) << at.str() << std::right;
    if (v.reachedAt)
      report << "reached at " << std::setprecision(2) << *v.reachedAt << " s\n";
    else if (std::isfinite(v.closest))
      report << "not reached: closest " << std::setprecision(2) << v.closest << " m at " << v.closestAt << " s\n";
    else
      report << "not tried (waypoint " << tracker.reached() + 1 << " was not reached)\n";
  }
}

// The run's numbers after what drove it: ground, distance, speed, fitness, time, outputs.
void printRunNumbers(const SimulateArgs& args, const PreparedRun& prepared, const SimulationOutcome& outcome,
                     std::ostream& report) {
  const SimulationSettings& settings = prepared.settings;
  const RunResult& result = outcome.result;
  const double wall = outcome.wallSeconds, cpu = outcome.cpuSeconds;
  const double distance = result.distance.value_or(0);
  const double speedCm = 100.0 * result.speed.value_or(0);
  if (!settings.terrain.flat())
    report << "  terrain      " << terrainSpec(settings.terrain) << "; the centre climbed " << std::setprecision(4)
           << result.climb.value_or(0) << " m\n";
  report << "  distance     " << std::setprecision(4) << distance << " m\n"
         << "  speed        " << std::setprecision(3) << speedCm << " cm/s\n";
  if (result.measures) {
    const RunTaskMeasures m = taskMeasures(*result.measures);
    // Rounded to what is shown, so that a still robot turns 0.00°/s, not -0.00.
    const auto shown = [](double value, int decimals) {
      const double scale = std::pow(10.0, decimals);
      const double rounded = std::round(value * scale) / scale;
      return rounded == 0 ? 0.0 : rounded;
    };
    report << "  heading      " << std::setprecision(1) << shown(m.headingDeg, 1) << "° (the way the centre went)";
    if (m.yawRateDegS) report << "; turned " << std::setprecision(2) << shown(*m.yawRateDegS, 2) << "°/s";
    report << "\n";
    if (m.energy)
      report << "  energy       " << std::setprecision(2) << *m.energy << " J of servo work; cost of transport "
             << std::setprecision(2) << *m.costOfTransport << "\n";
  }
  if (prepared.fitness) {
    const FitnessMeasure& measure = prepared.fitness->definition();
    report << "  fitness      " << fitnessSpec(*prepared.fitness) << ": ";
    if (const auto score = prepared.fitness->score(result))
      report << std::setprecision(3) << *score * measure.displayScale()
             << (measure.unit().empty() ? "" : " " + measure.unit()) << "\n";
    else
      report << "not measured\n";
  }
  if (outcome.waypoints) printWaypoints(*outcome.waypoints, report);
  report << "  simulated    " << std::setprecision(3) << result.simulatedTime << " s in " << outcome.steps
         << " steps of " << std::setprecision(2) << settings.timestep * 1000 << " ms\n"
         << "  wall / CPU   " << std::setprecision(3) << wall << " s / " << cpu << " s  (" << std::setprecision(0)
         << (cpu > 0 ? result.simulatedTime / cpu : 0.0) << " simulated s per CPU s)\n";
  if (!args.trajectory.empty()) report << "  trajectory   " << args.trajectory << "\n";
  if (!args.traceHormones.empty()) report << "  hormones     " << args.traceHormones << "\n";
}

void simulate(const SimulateArgs& args) {
  // Outputs are checked before the run, written after it.
  std::optional<OutputFile> trajectoryFile, traceFile;
  if (!args.trajectory.empty()) trajectoryFile.emplace(args.trajectory, true);
  if (!args.traceHormones.empty()) traceFile.emplace(args.traceHormones, true);
  if (trajectoryFile && traceFile && trajectoryFile->isStandardOutput() && traceFile->isStandardOutput())
    throw Error("--trajectory and --trace-hormones cannot both go to standard output");
  std::error_code ec;
  if (trajectoryFile && traceFile && !trajectoryFile->isStream() &&
      std::filesystem::weakly_canonical(std::filesystem::absolute(args.trajectory), ec) ==
          std::filesystem::weakly_canonical(std::filesystem::absolute(args.traceHormones), ec))
    throw Error({args.traceHormones, 0}, "--trace-hormones names the --trajectory file " + args.trajectory +
                                             " too: the second would replace the first; give each its own file");
  // With a file on standard output the report goes to standard error.
  std::ostream& report =
      (trajectoryFile && trajectoryFile->isStandardOutput()) || (traceFile && traceFile->isStandardOutput())
          ? std::cerr
          : std::cout;
  PreparedRun prepared = prepareRun(args.run);
  refuseOutputOverInput(prepared, args.trajectory);
  refuseOutputOverInput(prepared, args.traceHormones);
  const LoadedRobot& loaded = prepared.loaded;
  const RobotDescription& robot = *loaded.robot;
  const RunOptions& options = prepared.options;
  HormoneController* hormones = prepared.hormones;
  std::ostringstream trace;
  if (hormones && !args.traceHormones.empty()) {
    trace << "step,from_module,from_connector,to_module,to_connector,type,payload\n";
    hormones->onDelivery([&trace](const DeliveredHormone& d) {
      trace << d.step << ',' << d.fromModule << ',' << name(d.fromConnector) << ',' << d.toModule << ','
            << name(d.toConnector) << ',' << typeName(d.hormone) << ',' << payloadText(d.hormone) << "\n";
    });
  }

  const SimulationOutcome outcome =
      runSimulation(prepared, trajectoryFile ? std::optional(args.samplePeriod) : std::nullopt);
  if (trajectoryFile) trajectoryFile->write(trajectoryCsv(*outcome.trajectory));
  if (traceFile) traceFile->write(trace.str());
  const std::string unrecognised = prepared.unrecognisedMessage();

  if (args.json) {
    report << simulationJson(prepared, outcome).dump(2) << "\n";
    return;
  }
  report << std::fixed;
  if (hormones) {
    report << robot.name() << ", hormone controller (" << protocolName(hormones->protocol()) << " protocol, "
           << (prepared.gaitModel ? prepared.gaitModel->name() : kDefaultGaitModelName)
           << " gait model, t_comm = " << std::setprecision(0) << options.communicationPeriod * 1000 << " ms)\n\n";
    printModuleTable(*hormones, report);
    report << "\n";
    if (!unrecognised.empty()) report << unrecognised << "\n";
    for (size_t i = 0; i < hormones->moduleCount(); ++i)
      if (!hormones->status(i).orientationTrusted)
        report << "  module " << i << " cannot trust its IMU: its reading is more than " << kImuTrustLimitDeg
               << " degrees from any quarter turn\n";
    if (const auto incomplete = incompleteDiscoveryMessage(prepared, outcome);
        unrecognised.empty() && !incomplete.empty())
      report << "  " << incomplete << "\n";
    const auto steps = hormones->discoverySteps();
    if (const auto complete = hormones->parametersCompleteTime(); steps && complete)
      report << "  discovery    " << *steps << " communication steps (" << std::setprecision(0)
             << static_cast<double>(*steps) * options.communicationPeriod * 1000
             << " ms) after the local IDs; parameters complete at " << std::setprecision(3) << *complete << " s\n";
    if (hormones->concurrent()) report << "  transport    " << transportText(hormones->transport()) << "\n";
    if (const auto& locking = outcome.phaseLocking; locking.sampled) {
      report << "  phase lock   ";
      if (locking.lockedAt)
        report << "neighbours within " << std::setprecision(0) << kPhaseLockedDeg << " degrees from "
               << std::setprecision(1) << *locking.lockedAt << " s; largest error since " << std::setprecision(2)
               << locking.maxErrorDeg << " degrees\n";
      else
        report << "not locked at the end (error " << std::setprecision(1) << locking.maxErrorDeg << " degrees)\n";
    }
    if (hormones->transport().threads) report << "  threads      " << hormones->moduleCount() << " module threads\n";
    if (outcome.scenario) printEvents(*outcome.scenario, *prepared.gaits, report);
  } else if (prepared.emulated) {
    printEmulatedModules(prepared, outcome, report);
  } else {
    report << robot.name() << ", " << prepared.description << "\n";
  }
  printRunNumbers(args, prepared, outcome, report);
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
  sub->add_option("--trajectory", args->trajectory,
                  "Write a CSV: time, centre x y z, every joint angle (- for standard output)");
  addNumberOption(sub, "--sample-period", args->samplePeriod, NumberRule::positive(3600, " s"),
                  "Trajectory sample period, s (default 0.01)");
  sub->add_option("--trace-hormones", args->traceHormones,
                  "Write every delivered hormone as CSV (step, from, to, type, payload; - for standard output)");
  args->run.addSimulateOptionsTo(sub);
  sub->add_flag("--json", args->json, "Print one JSON object");
  sub->callback([args] { simulate(*args); });
}

}  // namespace hormodular::cli
