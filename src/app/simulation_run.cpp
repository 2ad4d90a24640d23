// SPDX-License-Identifier: GPL-3.0-or-later
#include "app/simulation_run.hpp"

#include <algorithm>
#include <cmath>

#include "app/robot_json.hpp"
#include "app/stopwatch.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/firmware_program.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/robot/sensors.hpp"

namespace hormodular::app {

SimulationOutcome runSimulation(PreparedRun& run, std::optional<double> samplePeriod) {
  const RobotDescription& robot = *run.loaded.robot;
  const auto model = run.scenario ? MujocoModel::build(run.loaded.robot, run.settings, initialContactCapacity(robot),
                                                       std::nullopt, scenarioBolts(*run.scenario, robot))
                                  : MujocoModel::build(run.loaded.robot, run.settings);
  MujocoSimulation simulation(model);
  SimulationOutcome outcome;
  RunOptions options = run.options;
  if (samplePeriod) {
    outcome.trajectory.emplace();
    options.samplePeriod = *samplePeriod;
    options.sample = [&](double t, const RobotBackend&) {
      outcome.trajectory->time.push_back(t);
      outcome.trajectory->centre.push_back(simulation.centre());
      outcome.trajectory->jointAngles.push_back(simulation.jointAngles());
    };
  }
  if (run.hormones) {
    const long every =
        std::max(1L, std::lround(options.communicationPeriod / options.controlPeriodFor(simulation.stepPeriod())));
    options.afterControlStep = [&outcome, &run, every, before = options.afterControlStep](const ControlTick& tick) {
      if (before) before(tick);
      if (tick.step % every == 0) outcome.phaseLocking.sample(tick.time, run.hormones->phaseErrorDeg(tick.time));
    };
  }
  if (!run.waypoints.empty()) {
    outcome.waypoints.emplace(run.waypoints, run.waypointRadius);
    options.afterControlStep = [&outcome, &simulation, before = options.afterControlStep](const ControlTick& tick) {
      if (before) before(tick);
      outcome.waypoints->observe(tick.time, simulation.centre());
    };
  }
  const Stopwatch clock;
  if (run.scenario) {
    outcome.scenario = runScenario(simulation, *run.scenarioTarget, *run.scenario, options, run.gaits.get());
    outcome.result = outcome.scenario->result;
  } else {
    outcome.result = runController(simulation, *run.controller, options);
  }
  outcome.wallSeconds = clock.wallSeconds();
  outcome.cpuSeconds = clock.cpuSeconds();
  outcome.steps = simulation.stepCount();
  return outcome;
}

std::vector<EmulatedModuleStatus> emulatedStatuses(const PreparedRun& run) {
  std::vector<EmulatedModuleStatus> statuses;
  const EmulatedModules& e = run.emulated->emulator();
  for (int i = 0; i < e.modules(); ++i) statuses.push_back(e.status(i));
  return statuses;
}

std::vector<int> emulatedKeysDifferingFromCpp(const PreparedRun& run, const SimulationOutcome& outcome) {
  std::vector<int> differing;
  const std::vector<ModuleStatus> statuses =
      outcome.scenario ? outcome.scenario->beforeFirstEvent : run.emulated->statuses();
  for (size_t i = 0; i < statuses.size(); ++i) {
    const ModuleStatus& cpp = run.outcome->modules.at(i);
    if (statuses[i].key != cpp.key || statuses[i].configuration != cpp.configuration)
      differing.push_back(static_cast<int>(i));
  }
  return differing;
}

nlohmann::ordered_json emulatedModulesJson(const PreparedRun& run, const SimulationOutcome& outcome,
                                           const std::vector<EmulatedModuleStatus>& statuses) {
  const EmulatedModules& e = run.emulated->emulator();
  std::uint32_t dropped = 0, control = 0, communication = 0, rule = 0, evaluations = 0;
  for (const auto& s : statuses) {
    dropped += s.framesDropped + s.framesOverflow;
    control = std::max(control, s.busiestControlCycles);
    communication = std::max(communication, s.busiestCommunicationCycles);
    rule = std::max(rule, s.busiestRuleCycles);
    evaluations += s.ruleEvaluations;
  }
  nlohmann::ordered_json j;
  j["mcu"] = "ATmega2560";
  j["clock_hz"] = EmulatedModules::kClockHz;
  if (const auto* build = run.emulated->firmware()) {
    j["flash_bytes"] = build->flashBytes;
    j["ram_bytes"] = build->ramBytes;
    j["rule_hidden_units"] = build->ruleHidden;
  }
  j["cycles_per_control_step"] = control;              // the busiest, of 320 000 in its 20 ms
  j["cycles_per_communication_step"] = communication;  // of 1 600 000 in its 100 ms
  j["cycles_per_rule_evaluation"] = rule;              // the busiest, once per change of a module's place
  j["rule_evaluations"] = evaluations;                 // over every module
  j["frames_dropped"] = dropped;
  j["bytes_sent"] = e.bytesSent();
  j["realtime_factor"] = outcome.wallSeconds > 0 ? outcome.result.simulatedTime / outcome.wallSeconds : 0.0;
  j["keys_as_cpp"] = emulatedKeysDifferingFromCpp(run, outcome).empty();
  nlohmann::ordered_json modules = nlohmann::ordered_json::array();
  for (size_t i = 0; i < statuses.size(); ++i) {
    const auto& s = statuses[i];
    modules.push_back({{"index", i},
                       {"local_id", s.localId ? nlohmann::json(*s.localId) : nlohmann::json()},
                       {"root", s.root},
                       {"signature", s.signature ? nlohmann::json(signatureText(*s.signature)) : nlohmann::json()},
                       {"key", s.key ? nlohmann::json(*s.key) : nlohmann::json()},
                       {"discovered_step", s.discoveredStep ? nlohmann::json(*s.discoveredStep) : nlohmann::json()},
                       {"gait", s.gaitName()},
                       {"cycles", e.cycles(static_cast<int>(i))}});
  }
  j["modules"] = modules;
  return j;
}

namespace {

// The frames every module's firmware dropped, overflowed or ignored, summed.
nlohmann::ordered_json firmwareFramesJson(const HormoneController& hormones) {
  FirmwareFrameCounts total;
  for (size_t i = 0; i < hormones.moduleCount(); ++i)
    if (const auto counts = firmwareFrameCounts(hormones.program(i))) {
      total.dropped += counts->dropped;
      total.overflow += counts->overflow;
      total.ignored += counts->ignored;
    }
  return {{"dropped", total.dropped}, {"overflow", total.overflow}, {"ignored", total.ignored}};
}

// Each module's status; the thesis protocols report configuration IDs, the others signatures.
nlohmann::ordered_json moduleStatusesJson(const HormoneController& hormones, bool thesis) {
  nlohmann::ordered_json modules = nlohmann::ordered_json::array();
  for (size_t i = 0; i < hormones.moduleCount(); ++i) {
    const ModuleStatus m = hormones.status(i);
    nlohmann::ordered_json module;
    module["index"] = i;
    module["local_id"] = m.localId ? nlohmann::json(m.localId->value()) : nlohmann::json();
    module["role"] = roleName(m.role);
    if (thesis) module["configuration_id"] = m.configuration ? nlohmann::json(*m.configuration) : nlohmann::json();
    if (!thesis)
      module["configuration"] = m.configuration ? nlohmann::json(signatureText(*m.configuration)) : nlohmann::json();
    module["key"] = m.key ? nlohmann::json(*m.key) : nlohmann::json();
    module["discovered_step"] = m.discoveredStep ? nlohmann::json(*m.discoveredStep) : nlohmann::json();
    module["gait"] = gaitOriginName(m.gait);
    if (m.rulePlace) module["rule_place"] = rulePlaceJson(*m.rulePlace);
    if (!m.orientationTrusted) module["orientation_trusted"] = false;
    modules.push_back(module);
  }
  return modules;
}

nlohmann::ordered_json scenarioEventsJson(const PreparedRun& run, const ScenarioOutcome& scenario) {
  nlohmann::ordered_json events = nlohmann::ordered_json::array();
  for (const EventReport& e : scenario.events) {
    nlohmann::ordered_json event;
    event["time"] = e.event.time;
    event["kind"] = kindName(e.event.kind);
    event["event"] = e.event.text;
    event["step"] = e.step;
    event["noticed_step"] = e.noticedStep ? nlohmann::json(*e.noticedStep) : nlohmann::json();
    event["rediscovered_step"] = e.rediscoveredStep ? nlohmann::json(*e.rediscoveredStep) : nlohmann::json();
    event["module"] = e.reportedModule;
    event["configuration"] = e.configuration ? nlohmann::json(signatureText(*e.configuration)) : nlohmann::json();
    const auto name = e.configuration ? run.gaits->robotNames.find(*e.configuration) : run.gaits->robotNames.end();
    event["configuration_name"] = name != run.gaits->robotNames.end() ? nlohmann::json(name->second) : nlohmann::json();
    event["configuration_has_gait"] = e.configuration ? nlohmann::json(e.configurationHasGait) : nlohmann::json();
    event["speed_before_cm_s"] = e.speedBeforeCmS;
    event["speed_after_cm_s"] = e.speedAfterCmS;
    events.push_back(event);
  }
  return events;
}

}  // namespace

nlohmann::ordered_json simulationJson(const PreparedRun& run, const SimulationOutcome& outcome) {
  const RobotDescription& robot = *run.loaded.robot;
  const HormoneController* hormones = run.hormones;
  const auto& outcomeOfProtocol = run.outcome;
  const RunOptions& options = run.options;
  const SimulationSettings& settings = run.settings;
  const double distance = outcome.result.distance.value_or(0);
  const double speedCm = 100.0 * outcome.result.speed.value_or(0);
  // What the modules of this run found, not only what the protocol gives the robot.
  const std::optional<std::uint64_t> found = configurationFoundInRun(run, outcome);
  const bool recognised = !outcomeOfProtocol || found.has_value();
  const std::string unrecognised = run.unrecognisedMessage();
  nlohmann::ordered_json j;
  j["robot"] = robot.name();
  j["controller"] = hormones ? "hormones" : run.emulated ? "emulated-modules" : run.ownController ? "own" : "open-loop";
  if (run.emulated) j["emulated"] = emulatedModulesJson(run, outcome, emulatedStatuses(run));
  if (hormones) {
    const bool thesis = !hormones->protocol().usesIndex();  // configuration IDs, not signatures
    j["protocol"] = protocolName(hormones->protocol());
    j["program"] = run.moduleProgram;
    if (run.moduleProgram == "firmware") j["firmware_frames"] = firmwareFramesJson(*hormones);
    j["configuration_recognised"] = recognised;
    j["configuration"] = found ? nlohmann::json(configurationText(hormones->protocol(), *found)) : nlohmann::json();
    if (thesis) j["configuration_id"] = found ? nlohmann::json(*found) : nlohmann::json();
    j["configuration_has_gait"] = found ? nlohmann::json(run.configurationHasGait()) : nlohmann::json();
    if (!unrecognised.empty()) {
      j["head_module"] =
          outcomeOfProtocol->headModule ? nlohmann::json(*outcomeOfProtocol->headModule) : nlohmann::json();
      if (thesis)
        j["head_heard_limbs"] = outcomeOfProtocol->unrecognisedLegCount
                                    ? nlohmann::json(*outcomeOfProtocol->unrecognisedLegCount)
                                    : nlohmann::json();
      j["message"] = unrecognised;
    }
    const auto steps = hormones->discoverySteps();
    const auto complete = hormones->parametersCompleteTime();
    j["discovery_steps"] = steps ? nlohmann::json(*steps) : nlohmann::json();
    j["discovery_time_s"] = complete ? nlohmann::json(*complete) : nlohmann::json();
    if (const auto incomplete = incompleteDiscoveryMessage(run, outcome); unrecognised.empty() && !incomplete.empty())
      j["message"] = incomplete;
    j["comm_period_s"] = options.communicationPeriod;
    j["gait_model"] = run.gaitModel ? run.gaitModel->name() : kDefaultGaitModelName;
    if (outcome.phaseLocking.sampled) {
      const auto& locking = outcome.phaseLocking;
      j["phase_locking"] = {{"locked_at_s", locking.lockedAt ? nlohmann::json(*locking.lockedAt) : nlohmann::json()},
                            {"max_error_deg", locking.maxErrorDeg}};
    }
    j["max_payload_bytes"] = hormones->maxPayloadBytes();
    j["modules"] = moduleStatusesJson(*hormones, thesis);
    if (hormones->concurrent()) {
      const TransportSettings& t = hormones->transport();
      j["transport"] = {{"loss", t.loss},          {"duplicate", t.duplicate},      {"latency_ms", t.latencyMs},
                        {"drift_ppm", t.driftPpm}, {"random_phase", t.randomPhase}, {"seed", t.seed}};
    }
  }
  if (outcome.scenario) j["events"] = scenarioEventsJson(run, *outcome.scenario);
  j["terrain"] = terrainSpec(settings.terrain);
  j["distance_m"] = distance;
  j["climb_m"] = outcome.result.climb ? nlohmann::json(*outcome.result.climb) : nlohmann::json();
  j["speed_cm_s"] = speedCm;
  if (outcome.result.measures) {
    const RunTaskMeasures m = taskMeasures(*outcome.result.measures);
    const auto orNull = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
    j["displacement_m"] = m.displacement;
    j["heading_deg"] = m.headingDeg;
    j["yaw_rate_deg_s"] = orNull(m.yawRateDegS);
    j["energy_j"] = orNull(m.energy);
    j["cost_of_transport"] = orNull(m.costOfTransport);
  }
  if (outcome.waypoints) {
    nlohmann::ordered_json route = nlohmann::ordered_json::array();
    for (const WaypointVisit& v : outcome.waypoints->visits())
      route.push_back({{"x", v.at.x},
                       {"y", v.at.y},
                       {"reached_s", v.reachedAt ? nlohmann::json(*v.reachedAt) : nlohmann::json()},
                       {"closest_m", std::isfinite(v.closest) ? nlohmann::json(v.closest) : nlohmann::json()},
                       {"closest_s", std::isfinite(v.closest) ? nlohmann::json(v.closestAt) : nlohmann::json()}});
    j["waypoints"] = {
        {"radius_m", outcome.waypoints->radius()}, {"reached", outcome.waypoints->reached()}, {"route", route}};
  }
  if (run.fitness) {
    const FitnessMeasure& measure = run.fitness->definition();
    const auto score = run.fitness->score(outcome.result);
    j["fitness"] = {{"name", fitnessSpec(*run.fitness)},
                    {"score", score ? nlohmann::json(*score * measure.displayScale()) : nlohmann::json()},
                    {"unit", measure.unit()}};
  }
  j["sim_time_s"] = outcome.result.simulatedTime;
  j["steps"] = outcome.steps;
  j["dt_s"] = settings.timestep;
  j["control_period_s"] = options.controlPeriodFor(settings.timestep);
  j["wall_time_s"] = outcome.wallSeconds;
  j["cpu_time_s"] = outcome.cpuSeconds;
  j["sim_seconds_per_cpu_second"] = outcome.cpuSeconds > 0 ? outcome.result.simulatedTime / outcome.cpuSeconds : 0.0;
  j["peak_memory_mib"] = peakMemoryMiB();
  return j;
}

std::optional<std::uint64_t> configurationFoundInRun(const PreparedRun& run, const SimulationOutcome& outcome) {
  if (!run.hormones || !run.outcome || !run.outcome->configuration) return std::nullopt;
  const std::vector<ModuleStatus> statuses =
      outcome.scenario ? outcome.scenario->beforeFirstEvent : run.hormones->statuses();
  const bool all = std::all_of(statuses.begin(), statuses.end(), [&](const ModuleStatus& m) {
    return m.key && m.configuration == run.outcome->configuration;
  });
  return all ? run.outcome->configuration : std::nullopt;
}

std::string incompleteDiscoveryMessage(const PreparedRun& run, const SimulationOutcome& outcome) {
  const HormoneController& hormones = *run.hormones;
  const bool found = !run.outcome || !run.outcome->configuration || configurationFoundInRun(run, outcome);
  if (hormones.discoverySteps() && found) return {};
  std::vector<int> untrusted;
  for (size_t i = 0; i < hormones.moduleCount(); ++i)
    if (!hormones.status(i).orientationTrusted) untrusted.push_back(static_cast<int>(i));
  const bool beforeEvent = outcome.scenario && !outcome.scenario->events.empty();
  std::string message = beforeEvent && hormones.discoverySteps()
                            ? "discovery had not completed when the first event happened (t = " +
                                  formatNumber(outcome.scenario->events.front().event.time) + " s)"
                            : "discovery did not complete in this run";
  if (!untrusted.empty())
    message += ": " + modulesText(untrusted) +
               (untrusted.size() > 1 ? " cannot trust their IMU" : " cannot trust its IMU") + " (more than " +
               formatNumber(kImuTrustLimitDeg) + " degrees from any quarter turn)";
  if (!found)
    message += std::string(untrusted.empty() ? ": " : "; ") + "the modules did not all find configuration " +
               configurationText(hormones.protocol(), *run.outcome->configuration) +
               " (the one a lossless run gives) or their keys";
  return message + "; modules without parameters held still";
}

}  // namespace hormodular::app
