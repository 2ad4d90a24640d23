// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/hormone_controller.hpp"

#include <algorithm>
#include <atomic>
#include <barrier>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <thread>

#include "hormodular/files.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormones/dry_run.hpp"

namespace hormodular {

namespace {
// Communications due within this of a control tick happen at that tick (the tick times are
// products of integers and the control period, the communication times sums of periods).
constexpr double kTimeSlack = 1e-9;

bool laterInFlight(double aArrival, std::uint64_t aOrder, double bArrival, std::uint64_t bOrder) {
  return aArrival != bArrival ? aArrival > bArrival : aOrder > bOrder;
}
}  // namespace

// One thread per module program. The main thread hands out a job (communicate, or a joint target)
// and waits at the barrier until every module has done its own part.
class HormoneController::ModuleThreads {
 public:
  explicit ModuleThreads(size_t modules) : meet_(static_cast<std::ptrdiff_t>(modules) + 1) {
    for (size_t i = 0; i < modules; ++i)
      threads_.emplace_back([this, i] {
        for (;;) {
          meet_.arrive_and_wait();
          if (quit_.load()) return;
          job_(i);
          meet_.arrive_and_wait();
        }
      });
  }
  ~ModuleThreads() {
    quit_ = true;
    meet_.arrive_and_wait();
    for (auto& t : threads_) t.join();
  }
  void run(const std::function<void(size_t)>& job) {
    job_ = job;
    meet_.arrive_and_wait();
    meet_.arrive_and_wait();
  }

 private:
  std::barrier<> meet_;
  std::function<void(size_t)> job_;
  std::atomic<bool> quit_{false};
  std::vector<std::thread> threads_;
};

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
    const double ppm = transport_.driftPpm * (2 * uniform() - 1);
    rate_.push_back(1 + ppm * 1e-6);
  }
  for (size_t i = 0; i < n; ++i) phase_.push_back(transport_.randomPhase ? uniform() * transport_.commPeriod : 0.0);
  clockAt_.assign(n, 0.0);
  realAt_.assign(n, 0.0);
  localStep_.assign(n, 0);
}

double HormoneController::uniform() {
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
          if (loss > 0 && uniform() < loss) continue;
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
        if (loss > 0 && uniform() < loss) continue;
        const int copies = transport_.duplicate > 0 && uniform() < transport_.duplicate ? 2 : 1;
        for (int copy = 0; copy < copies; ++copy) {
          const double delay = transport_.latencyMs > 0 ? transport_.latencyMs * 1e-3 * (0.5 + uniform()) : 0.0;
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

namespace {

// Concurrent: lost or late hormones can give a module a wrong local ID, and so a wrong key, for a
// while; the protocol then corrects itself. So the run goes on for the whole horizon, and a module
// counts as discovered from the step after which its key (and configuration, and parameters with
// gaits) no longer change; the local IDs likewise.
ProtocolOutcome runConcurrentDry(const RobotPtr& robot, const ModuleProgramSetup& setup,
                                 const TransportSettings& transport) {
  HormoneController controller(robot, setup, transport);
  ProtocolOutcome outcome;
  outcome.protocol = setup.protocol;
  const size_t n = controller.moduleCount();
  const long horizon = concurrentDryRunPeriods(*robot);
  struct Track {
    ModuleStatus last;
    long keyFrom = 0, idFrom = 0;  // the step the key (local ID) last changed
  };
  std::vector<Track> tracks(n);
  struct Held {
    std::optional<LocalId> localId;
    std::optional<GaitTable::Key> key;
    std::optional<std::uint64_t> configuration;
    bool parameters = false;
    bool operator==(const Held&) const = default;
  };
  std::vector<std::vector<Held>> history;  // per step, what every module held
  for (long k = 0; k <= horizon; ++k) {
    controller.advanceTo(static_cast<double>(k) * transport.commPeriod, RobotSensors{});
    history.emplace_back();
    for (size_t i = 0; i < n; ++i) {
      const ModuleStatus s = controller.status(i);
      history.back().push_back({s.localId, s.key, s.configuration, s.parameters.has_value()});
      Track& t = tracks[i];
      if (s.localId != t.last.localId) t.idFrom = k;
      if (s.key != t.last.key || s.configuration != t.last.configuration ||
          s.parameters.has_value() != t.last.parameters.has_value())
        t.keyFrom = k;
      t.last = s;
    }
  }
  for (const Track& t : tracks) outcome.modules.push_back(t.last);
  outcome.maxPayloadBytes = controller.maxPayloadBytes();
  bool complete = n > 0;
  long lastChange = 0;
  outcome.keySteps.assign(n, std::nullopt);
  for (size_t i = 0; i < n; ++i) {
    const auto& m = outcome.modules[i];
    if (m.key) outcome.keySteps[i] = tracks[i].keyFrom;
    complete = complete && m.key && m.localId && (!setup.gaits || m.parameters);
    lastChange = std::max({lastChange, tracks[i].keyFrom, tracks[i].idFrom});
  }
  nameHeads(outcome);
  // Agreed: every module ends with what the protocol gives this robot without loss, delay or
  // drift (checked against a lock-step run of the same programs); stable: nothing changed for
  // the last quarter of the run. Anything else is reported as not settled, never as found.
  const ProtocolOutcome lossless = runProtocolDry(robot, setup);
  for (size_t i = 0; i < n; ++i)
    if (outcome.modules[i].key != lossless.modules[i].key ||
        outcome.modules[i].configuration != lossless.modules[i].configuration)
      outcome.disagreeing.push_back(static_cast<int>(i));
  outcome.settled =
      complete && outcome.disagreeing.empty() && outcome.heads.size() <= 1 && horizon - lastChange >= horizon / 4;
  if (outcome.settled) {
    // The first step in which every module held the local ID it ends with, and the first from
    // there in which every module held everything it ends with.
    size_t ids = 0;
    const auto idsFinal = [&](size_t k) {
      for (size_t i = 0; i < n; ++i)
        if (history[k][i].localId != history.back()[i].localId) return false;
      return true;
    };
    while (!idsFinal(ids)) ++ids;
    size_t keys = ids;
    while (history[keys] != history.back()) ++keys;
    outcome.firstCompleteStep = static_cast<long>(keys);
    outcome.discoveryCompleteStep = lastChange;
    outcome.discoverySteps = static_cast<long>(keys - ids);
  }
  return outcome;
}

}  // namespace

ProtocolOutcome runProtocolDry(const RobotPtr& robot, const ModuleProgramSetup& setup,
                               const TransportSettings& transport) {
  if (transport.concurrent()) return runConcurrentDry(robot, setup, transport);
  HormoneController controller(robot, setup);
  ProtocolOutcome outcome;
  outcome.protocol = setup.protocol;
  DryRunWatch watch(controller.moduleCount(), setup.gaits != nullptr, dryRunQuietSteps(*robot),
                    dryRunStepLimit(*robot));
  for (long k = 0;; ++k) {
    controller.communicate(k, ControlTick{}, RobotSensors{});
    controller.deliver(k);
    if (!watch.goOn(k, controller.statuses())) break;
  }
  outcome.keySteps = watch.keySteps();
  outcome.settled = watch.settled();
  outcome.modules = controller.statuses();
  outcome.maxPayloadBytes = controller.maxPayloadBytes();
  nameHeads(outcome);
  if (setup.gaits) {
    outcome.discoveryCompleteStep = controller.discoveryCompleteStep();
  } else if (std::all_of(outcome.keySteps.begin(), outcome.keySteps.end(),
                         [](const auto& s) { return s.has_value(); })) {
    outcome.discoveryCompleteStep = **std::max_element(outcome.keySteps.begin(), outcome.keySteps.end());
  }
  if (!outcome.settled) outcome.discoveryCompleteStep.reset();
  if (outcome.discoveryCompleteStep && controller.localIdsKnownStep())
    outcome.discoverySteps = *outcome.discoveryCompleteStep - *controller.localIdsKnownStep();
  return outcome;
}

std::string configurationText(Protocol protocol, std::uint64_t configuration) {
  return protocol.definition().configurationText(configuration);
}

std::string modulesText(const std::vector<int>& modules) {
  std::string text = modules.size() == 1 ? "module " : "modules ";
  for (size_t i = 0; i < modules.size(); ++i)
    text += (i == 0 ? "" : i + 1 == modules.size() ? " and " : ", ") + std::to_string(modules[i]);
  return text;
}

std::string severalHeadsText(const ProtocolOutcome& outcome) {
  return modulesText(outcome.heads) + (outcome.heads.size() == 2 ? " both" : " all") + " act as the head";
}

void checkProtocolAgrees(const ProtocolOutcome& outcome, const RobotDescription& robot) {
  if (outcome.heads.size() > 1)
    throw Error({robot.sourceFile(), 0}, "the " + protocolName(outcome.protocol) +
                                             " protocol does not recognise this robot (" + severalHeadsText(outcome) +
                                             "; it knows the thesis' three robots): use --protocol tree");
  if (!outcome.settled)
    throw Error({robot.sourceFile(), 0}, "the " + protocolName(outcome.protocol) +
                                             " protocol does not settle on this robot (its modules keep changing "
                                             "their keys)" +
                                             (outcome.protocol.definition().unrecognisedAdvice().empty()
                                                  ? ""
                                                  : ": " + outcome.protocol.definition().unrecognisedAdvice()));
}

std::vector<GaitTable::Key> protocolKeys(const ProtocolOutcome& outcome, const RobotDescription& robot) {
  checkProtocolAgrees(outcome, robot);
  if (!outcome.configuration)
    throw Error({robot.sourceFile(), 0},
                outcome.protocol == Protocol::thesis()
                    ? "the thesis protocol does not recognise this robot (the head heard " +
                          std::to_string(outcome.unrecognisedLegCount.value_or(0)) +
                          " limbs; it knows 2, 3 and 4): use --protocol tree"
                    : "the " + outcome.protocol.name() + " protocol found no configuration for this robot");
  std::vector<GaitTable::Key> keys;
  std::map<GaitTable::Key, size_t> owner;
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    const auto& key = outcome.modules[i].key;
    if (!key) throw Error("module " + std::to_string(i) + " gets no gait-table key from the protocol");
    if (outcome.protocol.definition().uniqueKeys())
      if (const auto [it, inserted] = owner.emplace(*key, i); !inserted)
        throw Error("modules " + std::to_string(it->second) + " and " + std::to_string(i) + " got the same key " +
                    std::to_string(*key) + " (a hash collision: please report this robot)");
    keys.push_back(*key);
  }
  return keys;
}

void checkGaitLibraryCovers(const ProtocolOutcome& outcome, const GaitLibrary& gaits, const std::string& source) {
  if (!outcome.configuration) return;  // nothing to look up: the modules will hold still
  const auto config = *outcome.configuration;
  if (gaits.protocol != outcome.protocol)
    throw Error({source, 0}, "the gait folder is keyed for the " + protocolName(gaits.protocol) +
                                 " protocol, not the " + protocolName(outcome.protocol) + " protocol (--protocol " +
                                 protocolName(gaits.protocol) + ", or another --gaits)");
  const auto table = gaits.tables.find(config);
  if (table == gaits.tables.end()) {
    if (outcome.protocol.usesIndex()) return;
    throw Error({source, 0}, "no gait table for configuration " + std::to_string(config) + " (" +
                                 configurationText(outcome.protocol, config) + "): expected T" +
                                 std::to_string(config) + ".txt");
  }
  if (!gaits.frequencies.find(config))
    throw Error({source, 0}, "the frequency table has no row for configuration " + std::to_string(config) + " (" +
                                 configurationText(outcome.protocol, config) + ")");
  const auto file = gaits.tableSources.find(config);
  const std::string tableName =
      file != gaits.tableSources.end() ? file->second.filename().string() : "T" + std::to_string(config) + ".txt";
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    const auto& m = outcome.modules[i];
    if (m.key && !table->second.contains(*m.key))
      throw Error({source, 0}, "module " + std::to_string(i) + " (" + roleName(m.role) + ") will look up key " +
                                   std::to_string(*m.key) + ", which " + tableName + " lacks");
  }
}

}  // namespace hormodular
