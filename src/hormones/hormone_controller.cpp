// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/hormone_controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hormodular/files.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormodular/portable_random.hpp"
#include "hormones/concurrent_transport.hpp"
#include "hormones/dry_run.hpp"
#include "hormones/hormone_links.hpp"
#include "hormones/module_threads.hpp"

namespace hormodular {

HormoneController::~HormoneController() = default;

HormoneController::HormoneController(RobotPtr robot, ModuleProgramSetup setup, TransportSettings transport)
    : robot_(std::move(robot)), setup_(std::move(setup)), links_(std::make_unique<HormoneLinks>(*robot_, transport)) {
  setup_.linkLatency = transport.latencyMs * 1e-3;
  for (int i = 0; i < robot_->moduleCount(); ++i) programs_.push_back(makeModuleProgram(setup_));
  const size_t n = programs_.size();
  startPhase_.assign(n, std::nullopt);
  if (transport.randomPhase) {
    // A stream of its own: the clocks, phases and losses of a seed stay what they were.
    PortableRandom powerOn(transport.seed ^ 0x506f7765724f6e21ULL);
    for (auto& phase : startPhase_)
      phase = static_cast<double>(powerOn.next() >> 11) * 0x1.0p-53 * 2 * 3.14159265358979323846;
  }
  ports_.resize(n);
  failure_.assign(n, std::nullopt);
  frozenAngle_.assign(n, 0.0);
  reoriented_.assign(n, false);
  if (transport.threads && transport.concurrent())
    throw Error("the thread mode runs the lock-step protocol: it does not combine with the concurrent transport");
  if (transport.threads) threads_ = std::make_unique<ModuleThreads>(n);
  idTime_.assign(n, std::nullopt);
  keyTime_.assign(n, std::nullopt);
  parametersTime_.assign(n, std::nullopt);
  if (transport.concurrent()) concurrent_ = std::make_unique<ConcurrentTransport>(n, *links_);
}

const TransportSettings& HormoneController::transport() const {
  return links_->settings();
}

std::optional<double> HormoneController::ownCommunicationPeriod() const {
  if (!concurrent_) return std::nullopt;  // lock step: the run's communicate() is the modules' step
  return links_->settings().commPeriod;
}

const Wiring& HormoneController::wiring() const {
  return links_->wiring();
}

void HormoneController::onDelivery(std::function<void(const DeliveredHormone&)> trace) {
  links_->onDelivery(std::move(trace));
}

std::size_t HormoneController::maxPayloadBytes() const {
  return links_->maxPayloadBytes();
}

// What module i's own sensors read. A run without IMU readings (the real robot: its boards have
// none) gives each module the orientation its robot file states; a module bolted on by a scenario
// reads the orientation the bolt gives it.
ModuleSensors HormoneController::sensorsOf(size_t module, const RobotSensors& sensors) const {
  ModuleSensors s;
  if (module < sensors.jointAnglesDeg.size()) s.jointAngleDeg = sensors.jointAnglesDeg[module];
  if (module < sensors.motion.size()) {
    const ModuleMotion& live = sensors.motion[module];
    s.imuLive = true;
    s.jointVelocityDegS = live.jointVelocityDegS;
    s.gravity = live.gravity;
    s.angularRateDegS = live.angularRateDegS;
  }
  if (reoriented_[module]) {
    s.orientation = links_->wiring().orientation(static_cast<int>(module));
  } else if (module < sensors.imu.size()) {
    s.orientation = sensors.imu[module].orientation;
    s.orientationTrusted = sensors.imu[module].trusted;
  } else {
    s.orientation = robot_->module(static_cast<int>(module)).orientation;
  }
  return s;
}

void HormoneController::communicate(long step, const ControlTick& tick, const RobotSensors& sensors) {
  if (concurrent_) return;  // the modules' own clocks decide (advanceTo)
  step_ = step;
  const auto one = [&](size_t i) {
    if (!failure_[i])
      programs_[i]->communicate(ports_[i], ModuleClock{step, tick.time, tick.dt, startPhase_[i]},
                                sensorsOf(i, sensors));
  };
  lastCommunication_ = tick.time;
  if (threads_) {
    threads_->run(one);
  } else {
    for (size_t i = 0; i < programs_.size(); ++i) one(i);
  }
  if (!localIdsKnown_ &&
      std::all_of(programs_.begin(), programs_.end(), [](const auto& p) { return p->status().localId.has_value(); }))
    localIdsKnown_ = step;
  if (!allHaveParameters_) allHaveParameters_ = discoveryCompleteStep().has_value();
}

void HormoneController::jointTargets(const ControlTick& tick, const RobotSensors& sensors, std::span<double> degrees) {
  if (concurrent_) advanceTo(tick.time, sensors);
  const auto one = [&](size_t i) {
    if (failure_[i]) {
      degrees[i] = *failure_[i] == FailureMode::Freeze || i >= sensors.jointAnglesDeg.size()
                       ? frozenAngle_[i]
                       : sensors.jointAnglesDeg[i];
      return;
    }
    const double time = concurrent_ ? concurrent_->localTime(i, tick.time) : tick.time;
    const long step = concurrent_ ? concurrent_->localStep(i) : step_;
    degrees[i] = programs_[i]->control(ModuleClock{step, time, tick.dt, startPhase_[i]}, sensorsOf(i, sensors));
  };
  if (threads_) {
    threads_->run(one);
  } else {
    for (size_t i = 0; i < programs_.size(); ++i) one(i);
  }
  if (!parametersComplete_ && allHaveParameters_) parametersComplete_ = tick.time;
}

void HormoneController::deliver(long step) {
  if (!concurrent_) links_->deliverLockStep(step, lastCommunication_, ports_, failure_);
}

void HormoneController::advanceTo(double time, const RobotSensors& sensors) {
  if (!concurrent_) return;
  while (const auto due = concurrent_->next(time)) {
    const size_t who = due->module;
    const double when = due->time;
    concurrent_->deliverBefore(when, *links_, ports_, failure_);
    step_ = concurrent_->stepContaining(when);
    if (!failure_[who]) {
      programs_[who]->communicate(ports_[who],
                                  ModuleClock{concurrent_->localStep(who), concurrent_->localTime(who, when),
                                              links_->settings().commPeriod, startPhase_[who]},
                                  sensorsOf(who, sensors));
      concurrent_->send(static_cast<int>(who), when, *links_, ports_[who]);
    } else {
      for (auto& port : ports_[who]) port = Port{};
    }
    concurrent_->stepDone(who);
    noteProgress(who, when);
  }
}

std::optional<long> HormoneController::keyStep(size_t module) const {
  const auto& t = keyTime_.at(module);
  if (!concurrent_ || !t) return std::nullopt;
  return concurrent_->firstStepFrom(*t);
}

// Only the module that just communicated can have changed.
void HormoneController::noteProgress(size_t module, double time) {
  const ModuleStatus s = programs_[module]->status();
  if (s.localId && !idTime_[module]) {
    idTime_[module] = time;
    ++withId_;
  }
  if (s.key && !keyTime_[module]) keyTime_[module] = time;
  if (s.discoveredStep && !parametersTime_[module]) {
    parametersTime_[module] = time;
    ++withParameters_;
  }
  if (withId_ == programs_.size() && !localIdsKnown_) localIdsKnown_ = concurrent_->firstStepFrom(time);
  if (withParameters_ == programs_.size()) allHaveParameters_ = true;
}

void HormoneController::detach(int module, Connector c) {
  links_->wiring().detach(module, c);
}

void HormoneController::attach(int module, Connector c, int other, Connector otherConnector, int rotation) {
  links_->wiring().attach(module, c, other, otherConnector, rotation);
  for (int m : links_->wiring().partOf(other)) reoriented_[static_cast<size_t>(m)] = true;
}

void HormoneController::fail(int module, FailureMode mode, double angleDeg) {
  failure_.at(static_cast<size_t>(module)) = mode;
  frozenAngle_[static_cast<size_t>(module)] = angleDeg;
  ports_[static_cast<size_t>(module)] = ModulePorts{};
}

void HormoneController::setLinkLoss(int module, Connector c, double fraction) {
  links_->setLinkLoss(module, c, fraction);
}

void HormoneController::setClockPpm(int module, double ppm, double now) {
  if (!concurrent_) throw Error("a module's clock can drift only in the concurrent mode");
  concurrent_->setClockPpm(static_cast<size_t>(module), ppm, now);
}

std::optional<double> HormoneController::phaseErrorDeg(double time) const {
  std::optional<double> worst;
  for (const PhasePair& p : phasePairs(time)) worst = std::max(worst.value_or(0.0), std::abs(p.errorDeg));
  return worst;
}

std::vector<HormoneController::PhasePair> HormoneController::phasePairs(double time) const {
  std::vector<std::optional<double>> phases;
  for (size_t i = 0; i < programs_.size(); ++i)
    phases.push_back(failure_[i] ? std::nullopt
                                 : programs_[i]->sharedPhase(concurrent_ ? concurrent_->localTime(i, time) : time));
  std::vector<PhasePair> pairs;
  const Wiring& wiring = links_->wiring();
  for (int a = 0; a < wiring.moduleCount(); ++a)
    for (Connector c : kAllConnectors) {
      const auto& connection = wiring.at(a, c);
      if (!connection || connection->module < a) continue;
      const auto& pa = phases[static_cast<size_t>(a)];
      const auto& pb = phases[static_cast<size_t>(connection->module)];
      if (!pa || !pb) continue;
      const double difference = std::remainder(*pa - *pb, 2 * std::numbers::pi);
      pairs.push_back({a, connection->module, difference * 180 / std::numbers::pi});
    }
  return pairs;
}

void PhaseLocking::sample(double time, std::optional<double> errorDeg) {
  if (!errorDeg) return;
  sampled = true;
  if (*errorDeg > kPhaseLockedDeg) {
    lockedAt.reset();
    maxErrorDeg = *errorDeg;
  } else if (!lockedAt) {
    lockedAt = time;
    maxErrorDeg = *errorDeg;
  } else {
    maxErrorDeg = std::max(maxErrorDeg, *errorDeg);
  }
}

std::vector<ModuleStatus> HormoneController::statuses() const {
  std::vector<ModuleStatus> all;
  for (const auto& p : programs_) all.push_back(p->status());
  return all;
}

std::optional<long> HormoneController::discoveryCompleteStep() const {
  if (concurrent_) {
    double last = 0;
    for (const auto& t : parametersTime_) {
      if (!t) return std::nullopt;
      last = std::max(last, *t);
    }
    return concurrent_->firstStepFrom(last);
  }
  long last = -1;
  for (const auto& p : programs_) {
    const auto discovered = p->status().discoveredStep;
    if (!discovered) return std::nullopt;
    last = std::max(last, *discovered);
  }
  return last;
}

std::optional<long> HormoneController::discoverySteps() const {
  const auto complete = discoveryCompleteStep();
  if (!complete || !localIdsKnown_) return std::nullopt;
  return *complete - *localIdsKnown_;
}

}  // namespace hormodular
