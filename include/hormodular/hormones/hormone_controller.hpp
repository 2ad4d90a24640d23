// SPDX-License-Identifier: GPL-3.0-or-later
// The hormone transport and the module programs of a robot, run in one thread. The transport is
// generic: every module runs the same program, and hormones travel only between bolted connectors.
//  - lock-step (the seed's deterministic mode): every module communicates in the same step and
//    hormones take one hop per communication step;
//  - concurrent (TransportSettings::concurrent()): every module runs on its own clock (drift in
//    ppm, a random phase of its communication period) and each hormone is sent when its module
//    communicates and arrives after a latency, or twice, or never (all drawn from the seed).
// Scenario events change the wiring (detach, attach), silence a module (fail), make a link lossy
// or a clock drift while the robot runs; the programs learn of it only through their ports.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "hormodular/hormones/module_program.hpp"
#include "hormodular/hormones/scenario_target.hpp"
#include "hormodular/portable_random.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/robot/scenario.hpp"
#include "hormodular/topology/robot_description.hpp"
#include "hormodular/topology/wiring.hpp"

namespace hormodular {

// How hormones travel between modules and how the modules' clocks run.
struct TransportSettings {
  double loss = 0;           // probability that a hormone is lost, 0..1
  double duplicate = 0;      // probability that a hormone arrives twice, 0..1
  double latencyMs = 0;      // mean delay; each hormone takes between 0.5 and 1.5 times this
  double driftPpm = 0;       // each module's clock runs fast or slow by up to this (uniform)
  bool randomPhase = false;  // each module starts its communication period at a random time in it
  std::uint64_t seed = 1;
  bool forceConcurrent = false;  // concurrent even when all of the above are ideal (clock events)
  // Lock-step only: every module program runs on a thread of its own; the threads meet at a
  // barrier around each communication and each control step, and hormones still go through the
  // controller's ports (the bus). Same results as one thread.
  bool threads = false;
  double commPeriod = 0.1;  // s, t_comm (the period of a module whose clock is exact)

  bool concurrent() const {
    return forceConcurrent || loss > 0 || duplicate > 0 || latencyMs > 0 || driftPpm > 0 || randomPhase;
  }
};

struct DeliveredHormone {
  long step = 0;
  int fromModule = 0;
  Connector fromConnector = Connector::Front;
  int toModule = 0;
  Connector toConnector = Connector::Front;
  Hormone hormone;
};

class HormoneController final : public ScenarioTarget {
 public:
  HormoneController(RobotPtr robot, ModuleProgramSetup setup, TransportSettings transport = {});
  ~HormoneController() override;

  void communicate(long step, const ControlTick& tick, const RobotSensors& sensors) override;
  void jointTargets(const ControlTick& tick, const RobotSensors& sensors, std::span<double> degrees) override;
  void deliver(long step) override;

  Protocol protocol() const { return setup_.protocol; }
  size_t moduleCount() const { return programs_.size(); }
  ModuleStatus status(size_t module) const { return programs_.at(module)->status(); }
  const ModuleProgram& program(size_t module) const { return *programs_.at(module); }
  std::vector<ModuleStatus> statuses() const override;
  // Called for every hormone that reaches a module.
  void onDelivery(std::function<void(const DeliveredHormone&)> trace) { trace_ = std::move(trace); }

  // The first step in which every module knows its local ID; the step in which the last module got
  // its parameters (nullopt while some module has none).
  std::optional<long> localIdsKnownStep() const { return localIdsKnown_; }
  std::optional<long> discoveryCompleteStep() const;
  std::optional<long> discoverySteps() const;
  // Measured from the run: the time (s, the clock the run gave jointTargets) of the first control
  // step in which every module drove its joint with its own parameters (nullopt until then).
  std::optional<double> parametersCompleteTime() const { return parametersComplete_; }
  // Coupled oscillators (cpg), for reports: over every pair of bolted, working modules that both
  // share a phase, the largest difference between their phases at `time` (s) — the error of their
  // phase difference from the one their gait table asks for — in degrees; nullopt without pairs.
  std::optional<double> phaseErrorDeg(double time) const;
  struct PhasePair {
    int a = 0, b = 0;     // bolted modules, a < b
    double errorDeg = 0;  // a's phase minus b's, in (-180, 180]
  };
  std::vector<PhasePair> phasePairs(double time) const;
  // The largest payload any delivered hormone carried, bytes.
  std::size_t maxPayloadBytes() const { return maxPayloadBytes_; }

  // Concurrent mode: runs every module communication due up to `time` (s); the lock-step mode
  // ignores it (the runner calls communicate and deliver). Dry runs call it with sensors {}.
  void advanceTo(double time, const RobotSensors& sensors);
  bool concurrent() const { return concurrent_; }
  // Concurrent mode: the step (of an exact clock) in which the module first had its key.
  std::optional<long> keyStep(size_t module) const;
  const TransportSettings& transport() const { return transport_; }
  // The communication step the robot is in, counted in periods of an exact clock.
  long currentStep() const { return step_; }

  // Scenario events, from the next communication on.
  void detach(int module, Connector c) override;
  void attach(int module, Connector c, int other, Connector otherConnector, int rotation) override;
  // The module stops talking; with Freeze its joint holds `angleDeg`.
  void fail(int module, FailureMode mode, double angleDeg) override;
  void setLinkLoss(int module, Connector c, double fraction) override;
  // Concurrent mode only (throws Error otherwise): the module's clock from now on.
  void setClockPpm(int module, double ppm, double now) override;
  bool failed(size_t module) const override { return failure_.at(module).has_value(); }
  const Wiring& wiring() const override { return wiring_; }

 private:
  ModuleSensors sensorsOf(size_t module, const RobotSensors& sensors) const;
  void route(int module, double sendTime);        // the module's output buffers onto the wires
  void noteProgress(size_t module, double time);  // after it communicated: has it its ID, key, parameters
  double lossOn(int module, Connector c) const;
  double fireTime(size_t module, long localStep) const;
  double localTime(size_t module, double time) const;
  double drawUniform();  // [0, 1) from the seed

  class ModuleThreads;
  std::unique_ptr<ModuleThreads> threads_;

  RobotPtr robot_;  // the physical robot as built; programs never see it
  Wiring wiring_;   // what is bolted now, for delivering hormones
  ModuleProgramSetup setup_;
  TransportSettings transport_;
  bool concurrent_ = false;
  std::vector<std::unique_ptr<ModuleProgram>> programs_;
  std::vector<ModulePorts> ports_;
  std::function<void(const DeliveredHormone&)> trace_;
  std::optional<long> localIdsKnown_;
  bool allHaveParameters_ = false;  // set after a communication step; parameters change only there
  std::optional<double> parametersComplete_;
  long step_ = 0;
  std::size_t maxPayloadBytes_ = 0;
  PortableRandom random_;
  std::vector<std::optional<FailureMode>> failure_;
  std::vector<double> frozenAngle_;
  std::vector<std::array<double, kConnectorCount>> linkLoss_;  // per module and connector
  std::vector<bool> reoriented_;                   // attached after the start: the IMU reads what the wiring says
  std::vector<std::optional<double>> startPhase_;  // radians: each module's power-on oscillator phase
  double lastCommunication_ = 0;                   // lock-step: the time of the last communication

  // Concurrent mode. A module's clock reads clockAt_ + (t − realAt_)·rate_ at real time t; it
  // communicates when its clock reads phase_ + k·t_comm (its step k).
  struct InFlight {
    double arrival = 0;
    std::uint64_t order = 0;  // ties in arrival keep the sending order
    int fromModule = 0;
    Connector fromConnector = Connector::Front;
    int toModule = 0;
    Connector toConnector = Connector::Front;
    Hormone hormone;
  };
  std::vector<double> rate_, clockAt_, realAt_, phase_;
  std::vector<long> localStep_;
  std::vector<InFlight> inFlight_;  // a heap on (arrival, order)
  std::uint64_t sent_ = 0;
  std::vector<std::optional<double>> idTime_, keyTime_, parametersTime_;
  size_t withId_ = 0, withParameters_ = 0;
};

// Phase locking of coupled oscillators over a run, from HormoneController::phaseErrorDeg samples:
// locked from the first sample after which every sample is within kPhaseLockedDeg.
inline constexpr double kPhaseLockedDeg = 10.0;
struct PhaseLocking {
  bool sampled = false;
  std::optional<double> lockedAt;  // s
  double maxErrorDeg = 0;          // since lockedAt; the last sample's while not locked
  void sample(double time, std::optional<double> errorDeg);
};

// Runs the protocol alone (no physics) until every module has its key (or a step limit) and
// returns each module's final state: what the protocol produces for this robot. Used to check the
// gait tables before a run, to key evolved gaits and by `discover`.
struct ProtocolOutcome {
  Protocol protocol = Protocol::thesis();
  std::vector<ModuleStatus> modules;
  std::vector<std::optional<long>> keySteps;   // the step from which each module holds the key it ends with
  std::optional<std::uint64_t> configuration;  // the one the head (root) found; none with several heads
  std::optional<int> headModule;               // the first head
  std::vector<int> heads;                      // every module acting as the head (more than one: not recognised)
  // Lock-step: the statuses stopped changing within the run. Concurrent: every module ended with
  // the key and configuration of the lossless run, and nothing changed in the run's last quarter.
  bool settled = true;
  std::vector<int> disagreeing;  // concurrent: the modules whose key or configuration the lossless run does not give
  std::optional<int> unrecognisedLegCount;  // thesis
  std::optional<long> discoverySteps;       // from all local IDs to the last key (or parameters, with gaits)
  std::optional<long> discoveryCompleteStep;
  std::size_t maxPayloadBytes = 0;
  // Concurrent dry runs: the first step in which every module held the key (and configuration) it
  // ends with; discoveryCompleteStep is the step after which none changed again (a neighbour that
  // dropped out for a moment under heavy loss makes the two differ).
  std::optional<long> firstCompleteStep;
};
ProtocolOutcome runProtocolDry(const RobotPtr& robot, const ModuleProgramSetup& setup,
                               const TransportSettings& transport = {});
// A lock-step dry run ends when the statuses settle, or after this many communication steps.
inline long dryRunStepLimit(const RobotDescription& robot) {
  return 4L * robot.moduleCount() + 20;
}

// In concurrent mode the dry run lasts this many communication periods per module of the robot
// (plus five modules' worth): far more than the ideal 2·radius + 1. Its discovery step is the one
// after which no module's key changes again within that horizon.
inline constexpr long kConcurrentDryPeriodsPerModule = 20;
inline long concurrentDryRunPeriods(const RobotDescription& robot) {
  return kConcurrentDryPeriodsPerModule * (robot.moduleCount() + 5);
}

// "module 3", "modules 0 and 5", "modules 0, 1 and 2".
std::string modulesText(const std::vector<int>& modules);
// "modules 0 and 5 both act as the head", for outcomes with several heads.
std::string severalHeadsText(const ProtocolOutcome& outcome);

// Throws Error when the modules would not agree on one robot: several heads, or statuses that did
// not settle (the thesis protocol on a tree it was not made for). No head at all is not an error
// here: the modules hold still.
void checkProtocolAgrees(const ProtocolOutcome& outcome, const RobotDescription& robot);

// The keys the protocol gives, by module index: throws Error when the protocol does not recognise
// the robot (thesis: no head or several), did not settle, or two modules got the same key (tree).
std::vector<GaitTable::Key> protocolKeys(const ProtocolOutcome& outcome, const RobotDescription& robot);

// Throws Error naming the module and key when a key the protocol produces is missing from a
// table the library has. A tree-protocol configuration with no table at all is not an error (the
// modules will hold still; see unknownConfigurationMessage()).
void checkGaitLibraryCovers(const ProtocolOutcome& outcome, const GaitLibrary& gaits, const std::string& source);

// The configuration as people read it: the thesis configuration's name, or the tree signature.
std::string configurationText(Protocol protocol, std::uint64_t configuration);

}  // namespace hormodular
