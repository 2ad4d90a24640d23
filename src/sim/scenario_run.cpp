// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/sim/scenario_run.hpp"

#include <algorithm>
#include <cmath>

#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/topology/wiring.hpp"

namespace hormodular {

namespace {

bool samePair(const SwitchableBolt& b, int module, Connector c, int other, Connector otherConnector) {
  return (b.module == module && b.connector == c && b.other == other && b.otherConnector == otherConnector) ||
         (b.module == other && b.connector == otherConnector && b.other == module && b.otherConnector == c);
}

// The bolt each detach or attach event switches (-1 for the other events). A detach switches off
// the bolt that holds the pair now; an attach reuses an open bolt of the same pair, direction and
// rotation, else gets a new one.
std::vector<size_t> eventBolts(const Scenario& scenario, const RobotDescription& robot,
                               std::vector<SwitchableBolt>* bolts) {
  Wiring wiring(robot);
  std::vector<size_t> of;
  std::vector<bool> shut;  // per bolt, whether it holds now
  for (const ScenarioEvent& e : scenario.events) {
    size_t chosen = static_cast<size_t>(-1);
    if (e.kind == ScenarioEventKind::Detach) {
      const Connection gone = wiring.detach(e.module, e.connector);
      for (size_t k = 0; k < bolts->size() && chosen == static_cast<size_t>(-1); ++k)
        if (shut[k] && samePair((*bolts)[k], e.module, e.connector, gone.module, gone.remote)) chosen = k;
      if (chosen == static_cast<size_t>(-1)) {  // bolted in the robot file
        bolts->push_back({e.module, e.connector, gone.module, gone.remote, gone.rotation, true});
        shut.push_back(true);
        chosen = bolts->size() - 1;
      }
      shut[chosen] = false;
    } else if (e.kind == ScenarioEventKind::Attach) {
      wiring.attach(e.module, e.connector, e.other, e.otherConnector, e.rotation);
      const SwitchableBolt wanted{e.module, e.connector, e.other, e.otherConnector, e.rotation, false};
      for (size_t k = 0; k < bolts->size() && chosen == static_cast<size_t>(-1); ++k) {
        SwitchableBolt candidate = (*bolts)[k];
        candidate.boltedAtStart = false;
        if (!shut[k] && candidate == wanted) chosen = k;
      }
      if (chosen == static_cast<size_t>(-1)) {
        bolts->push_back(wanted);
        shut.push_back(false);
        chosen = bolts->size() - 1;
      }
      shut[chosen] = true;
    }
    of.push_back(chosen);
  }
  return of;
}

struct Observation {
  long step = 0;
  double time = 0;
  std::array<double, 3> centre{};
  std::vector<ModuleStatus> modules;
};

bool rediscoveryDiffers(const ModuleStatus& a, const ModuleStatus& b) {
  return a.configuration != b.configuration || a.key != b.key || a.parameters.has_value() != b.parameters.has_value();
}

double speedBetween(const std::vector<Observation>& track, double from, double to) {
  if (!(to > from)) return 0;
  const auto at = [&](double t) {
    const auto it = std::lower_bound(track.begin(), track.end(), t - 1e-9,
                                     [](const Observation& o, double time) { return o.time < time; });
    return it == track.end() ? track.back() : *it;
  };
  const Observation a = at(from), b = at(to);
  if (!(b.time > a.time)) return 0;
  return 100.0 * std::hypot(b.centre[0] - a.centre[0], b.centre[1] - a.centre[1]) / (b.time - a.time);
}

std::string overlapText(const ScenarioEvent& e, double time, const PlacementOverlap& overlap) {
  return "at t = " + formatNumber(time) + " s this attach would put module " + std::to_string(overlap.module) +
         " inside " +
         (overlap.otherModule ? "module " + std::to_string(*overlap.otherModule) : std::string("the floor")) + " (" +
         formatNumber(std::round(overlap.depth * 1e4) / 10) + " mm deep; at most " +
         formatNumber(kPlacementOverlapLimit * 1000) + " mm is allowed): MuJoCo would push the part out and fling " +
         "the robot. Bolt module " + std::to_string(e.other) +
         " on with another connector or rotation, or at another time";
}

}  // namespace

void checkScenarioFitsRun(const Scenario& scenario, const RunOptions& options, double timestep,
                          const std::string& timeName) {
  // Events happen before a control step; the last one starts a control period before the end.
  const double period = options.controlPeriodFor(timestep);
  const double steps = std::round(options.duration / period);
  const double last = std::max(0.0, steps - 1) * period;
  for (const ScenarioEvent& e : scenario.events)
    if (e.time > last + 1e-9)
      throw Error({scenario.sourceFile, e.line},
                  "the event at " + formatNumber(e.time) + " s would never happen: the run ends at " + timeName + " " +
                      formatNumber(options.duration) + " s" +
                      (e.time < options.duration ? " (its last control step starts at " + formatNumber(last) + " s)"
                                                 : std::string()));
}

std::vector<SwitchableBolt> scenarioBolts(const Scenario& scenario, const RobotDescription& robot) {
  std::vector<SwitchableBolt> bolts;
  eventBolts(scenario, robot, &bolts);
  return bolts;
}

void applyToController(ScenarioTarget& controller, const ScenarioEvent& e, double now, double angleDeg) {
  switch (e.kind) {
    case ScenarioEventKind::Detach:
      controller.detach(e.module, e.connector);
      break;
    case ScenarioEventKind::Attach:
      controller.attach(e.module, e.connector, e.other, e.otherConnector, e.rotation);
      break;
    case ScenarioEventKind::Fail:
      controller.fail(e.module, e.failure, angleDeg);
      break;
    case ScenarioEventKind::Loss:
      controller.setLinkLoss(e.module, e.connector, e.fraction);
      break;
    case ScenarioEventKind::Clock:
      controller.setClockPpm(e.module, e.ppm, now);
      break;
  }
}

ScenarioOutcome runScenario(MujocoSimulation& simulation, ScenarioTarget& controller, const Scenario& scenario,
                            const RunOptions& options, const GaitLibrary* gaits) {
  std::vector<SwitchableBolt> bolts;
  const std::vector<size_t> boltOf = eventBolts(scenario, simulation.model().robot(), &bolts);
  if (bolts != simulation.model().bolts())
    throw Error("the simulation was not built for this scenario (build it with scenarioBolts())");
  ControlLoop loop(simulation, controller, options);
  const long stepsPerComm =
      std::max(1L, std::lround(options.communicationPeriod / options.controlPeriodFor(simulation.stepPeriod())));
  std::vector<Observation> track;
  std::vector<size_t> firstObservation;  // per event: the first observation after it
  std::vector<long> eventStep;           // per event: the communication step it happened in
  const auto observe = [&](long controlStep) {
    track.push_back({controlStep / stepsPerComm, loop.time(), simulation.centre(), controller.statuses()});
  };
  observe(0);
  size_t next = 0;
  long controlStep = 0;
  while (!loop.done()) {
    while (next < scenario.events.size() && scenario.events[next].time <= loop.time() + 1e-9) {
      const ScenarioEvent& e = scenario.events[next];
      const double angle =
          e.kind == ScenarioEventKind::Fail ? simulation.jointAngles().at(static_cast<size_t>(e.module)) : 0;
      if (e.kind == ScenarioEventKind::Detach) simulation.setBolted(boltOf[next], false);
      if (e.kind == ScenarioEventKind::Attach)
        if (const auto overlap = simulation.placeAndBolt(boltOf[next], controller.wiring().partOf(e.other)))
          throw Error({scenario.sourceFile, e.line}, overlapText(e, loop.time(), *overlap));
      if (e.kind == ScenarioEventKind::Fail && e.failure == FailureMode::Limp) simulation.setLimp(e.module, true);
      applyToController(controller, e, loop.time(), angle);
      firstObservation.push_back(track.size());
      eventStep.push_back(static_cast<long>(std::floor(loop.time() / options.communicationPeriod + 1e-9)));
      ++next;
    }
    loop.step();
    ++controlStep;
    if (controlStep % stepsPerComm == 0 || loop.done()) observe(controlStep);
  }
  ScenarioOutcome outcome;
  outcome.result = loop.result();
  outcome.beforeFirstEvent =
      firstObservation.empty() ? controller.statuses() : track[std::max<size_t>(firstObservation[0], 1) - 1].modules;
  for (size_t i = 0; i < firstObservation.size(); ++i) {
    const ScenarioEvent& e = scenario.events[i];
    EventReport report;
    report.event = e;
    const size_t first = firstObservation[i];
    // The window runs to the next event that happens later (events at one time share it).
    size_t end = track.size();
    for (size_t j = i + 1; j < firstObservation.size(); ++j)
      if (firstObservation[j] > first) {
        end = firstObservation[j];
        break;
      }
    const Observation& before = track[first > 0 ? first - 1 : 0];
    report.step = eventStep[i];
    for (size_t o = first; o < end && !report.noticedStep; ++o)
      for (size_t m = 0; m < before.modules.size(); ++m)
        if (!controller.failed(m) && track[o].modules[m].localId != before.modules[m].localId) {
          report.noticedStep = track[o].step;
          break;
        }
    for (size_t o = first; o < end; ++o) {
      const Observation& previous = track[o > 0 ? o - 1 : 0];
      for (size_t m = 0; m < previous.modules.size(); ++m)
        if (!controller.failed(m) && rediscoveryDiffers(previous.modules[m], track[o].modules[m]))
          report.rediscoveredStep = track[o].step;
    }
    // Whose configuration: the event's module, or (when it has failed) the first working module of its part.
    report.reportedModule = e.module;
    if (controller.failed(static_cast<size_t>(e.module)))
      for (int m : controller.wiring().partOf(e.module))
        if (!controller.failed(static_cast<size_t>(m))) {
          report.reportedModule = m;
          break;
        }
    const Observation& last = track[end > 0 ? end - 1 : 0];
    report.configuration = last.modules.at(static_cast<size_t>(report.reportedModule)).configuration;
    report.configurationHasGait = gaits && report.configuration && gaits->tables.count(*report.configuration);
    const double eventTime = first < track.size() ? track[first].time : outcome.result.simulatedTime;
    double previousTime = 0;
    for (size_t j = i; j-- > 0;)
      if (firstObservation[j] < first) {
        previousTime = track[firstObservation[j]].time;
        break;
      }
    const double endTime = end < track.size() ? track[end].time : outcome.result.simulatedTime;
    double settled = eventTime;
    if (report.rediscoveredStep)
      settled = std::max(eventTime, static_cast<double>(*report.rediscoveredStep) * options.communicationPeriod);
    report.speedBeforeCmS = speedBetween(track, previousTime, eventTime);
    report.speedAfterCmS = speedBetween(track, settled, endTime);
    outcome.events.push_back(report);
  }
  return outcome;
}

}  // namespace hormodular
