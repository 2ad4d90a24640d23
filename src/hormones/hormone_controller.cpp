// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/hormone_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "hormodular/files.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormones/dry_run.hpp"
#include "hormones/module_threads.hpp"

namespace hormodular {

namespace {
// Communications due within this of a control tick happen at that tick (the tick times are
// products of integers and the control period, the communication times sums of periods).
constexpr double kTimeSlack = 1e-9;

bool laterInFlight(double aArrival, std::uint64_t aOrder, double bArrival, std::uint64_t bOrder) {
  return aArrival != bArrival ? aArrival > bArrival : aOrder > bOrder;
}
}  // namespace

HormoneController::~HormoneController() = default;

HormoneController::HormoneController(RobotPtr robot, ModuleProgramSetup setup, TransportSettings transport)
    : robot_(std::move(robot)),
      wiring_(*robot_),
      setup_(std::move(setup)),
      transport_(transport),
      concurrent_(transport.concurrent()),
      random_(transport.seed) {
  setup_.linkLatency = transport_.latencyMs * 1e-3;
  for (int i = 0; i < robot_->moduleCount(); ++i) programs_.push_back(makeModuleProgram(setup_));
  const size_t n = programs_.size();
  startPhase_.assign(n, std::nullopt);
  if (transport_.randomPhase) {
    // A stream of its own: the clocks, phases and losses of a seed stay what they were.
    PortableRandom powerOn(transport_.seed ^ 0x506f7765724f6e21ULL);
    for (auto& phase : startPhase_)
      phase = static_cast<double>(powerOn.next() >> 11) * 0x1.0p-53 * 2 * 3.14159265358979323846;
  }
  ports_.resize(n);
  failure_.assign(n, std::nullopt);
  frozenAngle_.assign(n, 0.0);
  linkLoss_.assign(n, {0, 0, 0, 0});
  reoriented_.assign(n, false);
  if (transport_.threads && concurrent_)
    throw Error("the thread mode runs the lock-step protocol: it does not combine with the concurrent transport");
  if (transport_.threads) threads_ = std::make_unique<ModuleThreads>(n);
  idTime_.assign(n, std::nullopt);
  keyTime_.assign(n, std::nullopt);
  parametersTime_.assign(n, std::nullopt);
  if (!concurrent_) return;
  if (!(transport_.commPeriod > 0)) throw Error("the communication period must be positive");
  // Drawn in module order, clocks first: the same seed gives the same clocks whatever the transport.
  for (size_t i = 0; i < n; ++i) {
    const double ppm = transport_.driftPpm * (2 * drawUniform() - 1);
    rate_.push_back(1 + ppm * 1e-6);
  }
  for (size_t i = 0; i < n; ++i) phase_.push_back(transport_.randomPhase ? drawUniform() * transport_.commPeriod : 0.0);
  clockAt_.assign(n, 0.0);
  realAt_.assign(n, 0.0);
  localStep_.assign(n, 0);
}

double HormoneController::drawUniform() {
  return static_cast<double>(random_.next() >> 11) * 0x1.0p-53;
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
    s.orientation = wiring_.orientation(static_cast<int>(module));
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
    const double time = concurrent_ ? localTime(i, tick.time) : tick.time;
    const long step = concurrent_ ? localStep_[i] : step_;
    degrees[i] = programs_[i]->control(ModuleClock{step, time, tick.dt, startPhase_[i]}, sensorsOf(i, sensors));
  };
  if (threads_) {
    threads_->run(one);
  } else {
    for (size_t i = 0; i < programs_.size(); ++i) one(i);
  }
  if (!parametersComplete_ && allHaveParameters_) parametersComplete_ = tick.time;
}

double HormoneController::lossOn(int module, Connector c) const {
  const double link = linkLoss_[static_cast<size_t>(module)][code(c)];
  return 1 - (1 - transport_.loss) * (1 - link);
}

// Lock-step: hormones leave through the output buffers and reach only the connector bolted to the
// sender's, in time for the next step.
void HormoneController::deliver(long step) {
  if (concurrent_) return;
  for (int index = 0; index < wiring_.moduleCount(); ++index) {
    auto& ports = ports_[static_cast<size_t>(index)];
    for (Connector c : kAllConnectors) {
      auto& output = ports[code(c)].output;
      if (const auto& connection = wiring_.at(index, c);
          connection && !failure_[static_cast<size_t>(connection->module)]) {
        const double loss = lossOn(index, c);
        auto& input = ports_[static_cast<size_t>(connection->module)][code(connection->remote)].input;
        for (const Hormone& h : output) {
          if (loss > 0 && drawUniform() < loss) continue;
          input.push_back(h);
          input.back().arrivedAt = lastCommunication_;
          maxPayloadBytes_ = std::max(maxPayloadBytes_, payloadBytes(h));
          if (trace_) trace_({step, index, c, connection->module, connection->remote, h});
        }
      }
      output.clear();  // a free connector sends into the air
    }
  }
}

double HormoneController::fireTime(size_t module, long localStep) const {
  const double target = phase_[module] + static_cast<double>(localStep) * transport_.commPeriod;
  return realAt_[module] + (target - clockAt_[module]) / rate_[module];
}

double HormoneController::localTime(size_t module, double time) const {
  return clockAt_[module] + (time - realAt_[module]) * rate_[module];
}

// Concurrent: a module's outputs go on the wire when it communicates; each hormone arrives after
// the latency (or is lost, or arrives twice).
void HormoneController::route(int module, double sendTime) {
  auto& ports = ports_[static_cast<size_t>(module)];
  for (Connector c : kAllConnectors) {
    auto& output = ports[code(c)].output;
    if (const auto& connection = wiring_.at(module, c)) {
      const double loss = lossOn(module, c);
      for (const Hormone& h : output) {
        maxPayloadBytes_ = std::max(maxPayloadBytes_, payloadBytes(h));
        if (loss > 0 && drawUniform() < loss) continue;
        const int copies = transport_.duplicate > 0 && drawUniform() < transport_.duplicate ? 2 : 1;
        for (int copy = 0; copy < copies; ++copy) {
          const double delay = transport_.latencyMs > 0 ? transport_.latencyMs * 1e-3 * (0.5 + drawUniform()) : 0.0;
          inFlight_.push_back({sendTime + delay, sent_++, module, c, connection->module, connection->remote, h});
          std::push_heap(inFlight_.begin(), inFlight_.end(), [](const InFlight& a, const InFlight& b) {
            return laterInFlight(a.arrival, a.order, b.arrival, b.order);
          });
        }
      }
    }
    output.clear();
  }
}

void HormoneController::advanceTo(double time, const RobotSensors& sensors) {
  if (!concurrent_) return;
  const auto later = [](const InFlight& a, const InFlight& b) {
    return laterInFlight(a.arrival, a.order, b.arrival, b.order);
  };
  for (;;) {
    size_t who = programs_.size();
    double when = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < programs_.size(); ++i)
      if (const double t = fireTime(i, localStep_[i]); t < when) {
        when = t;
        who = i;
      }
    if (who == programs_.size() || when > time + kTimeSlack) break;
    // Hormones that arrived before this moment wait in the input buffers; one sent at this very
    // moment (latency 0) is read at the receiver's next communication, as in lock-step.
    while (!inFlight_.empty() && inFlight_.front().arrival < when) {
      std::pop_heap(inFlight_.begin(), inFlight_.end(), later);
      InFlight h = std::move(inFlight_.back());
      inFlight_.pop_back();
      const auto& now = wiring_.at(h.fromModule, h.fromConnector);
      if (!now || now->module != h.toModule || failure_[static_cast<size_t>(h.toModule)])
        continue;  // unbolted on the way
      auto& input = ports_[static_cast<size_t>(h.toModule)][code(h.toConnector)].input;
      input.push_back(h.hormone);
      input.back().arrivedAt = localTime(static_cast<size_t>(h.toModule), h.arrival);
      if (trace_)
        trace_({static_cast<long>(std::floor(h.arrival / transport_.commPeriod + kTimeSlack)), h.fromModule,
                h.fromConnector, h.toModule, h.toConnector, h.hormone});
    }
    step_ = static_cast<long>(std::floor(when / transport_.commPeriod + kTimeSlack));
    if (!failure_[who]) {
      programs_[who]->communicate(
          ports_[who], ModuleClock{localStep_[who], localTime(who, when), transport_.commPeriod, startPhase_[who]},
          sensorsOf(who, sensors));
      route(static_cast<int>(who), when);
    } else {
      for (auto& port : ports_[who]) port = Port{};
    }
    ++localStep_[who];
    noteProgress(who, when);
  }
}

std::optional<long> HormoneController::keyStep(size_t module) const {
  const auto& t = keyTime_.at(module);
  if (!concurrent_ || !t) return std::nullopt;
  return static_cast<long>(std::ceil(*t / transport_.commPeriod - kTimeSlack));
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
  const auto stepAt = [this](double t) { return static_cast<long>(std::ceil(t / transport_.commPeriod - kTimeSlack)); };
  if (withId_ == programs_.size() && !localIdsKnown_) localIdsKnown_ = stepAt(time);
  if (withParameters_ == programs_.size()) allHaveParameters_ = true;
}

void HormoneController::detach(int module, Connector c) {
  wiring_.detach(module, c);
}

void HormoneController::attach(int module, Connector c, int other, Connector otherConnector, int rotation) {
  wiring_.attach(module, c, other, otherConnector, rotation);
  for (int m : wiring_.partOf(other)) reoriented_[static_cast<size_t>(m)] = true;
}

void HormoneController::fail(int module, FailureMode mode, double angleDeg) {
  failure_.at(static_cast<size_t>(module)) = mode;
  frozenAngle_[static_cast<size_t>(module)] = angleDeg;
  ports_[static_cast<size_t>(module)] = ModulePorts{};
}

void HormoneController::setLinkLoss(int module, Connector c, double fraction) {
  linkLoss_.at(static_cast<size_t>(module))[code(c)] = fraction;
  if (const auto& connection = wiring_.at(module, c))
    linkLoss_[static_cast<size_t>(connection->module)][code(connection->remote)] = fraction;
}

void HormoneController::setClockPpm(int module, double ppm, double now) {
  if (!concurrent_) throw Error("a module's clock can drift only in the concurrent mode");
  const auto i = static_cast<size_t>(module);
  clockAt_[i] = localTime(i, now);
  realAt_[i] = now;
  rate_[i] = 1 + ppm * 1e-6;
}

std::optional<double> HormoneController::phaseErrorDeg(double time) const {
  std::optional<double> worst;
  for (const PhasePair& p : phasePairs(time)) worst = std::max(worst.value_or(0.0), std::abs(p.errorDeg));
  return worst;
}

std::vector<HormoneController::PhasePair> HormoneController::phasePairs(double time) const {
  std::vector<std::optional<double>> phases;
  for (size_t i = 0; i < programs_.size(); ++i)
    phases.push_back(failure_[i] ? std::nullopt : programs_[i]->sharedPhase(concurrent_ ? localTime(i, time) : time));
  std::vector<PhasePair> pairs;
  for (int a = 0; a < wiring_.moduleCount(); ++a)
    for (Connector c : kAllConnectors) {
      const auto& connection = wiring_.at(a, c);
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
    return static_cast<long>(std::ceil(last / transport_.commPeriod - kTimeSlack));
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
