// SPDX-License-Identifier: GPL-3.0-or-later
// The module programs of a robot and the transport between them, run in one thread. The transport
// is generic: every module runs the same program, and hormones travel only between bolted
// connectors (the wires: hormone_links.cpp; the concurrent transport: concurrent_transport.cpp).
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
#include "hormodular/hormones/transport_settings.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/robot/scenario.hpp"
#include "hormodular/topology/robot_description.hpp"
#include "hormodular/topology/wiring.hpp"

namespace hormodular {

class HormoneLinks;         // the wires (src/hormones/hormone_links.hpp)
class ConcurrentTransport;  // the modules' own clocks and the hormones in flight

class HormoneController final : public ScenarioTarget {
 public:
  HormoneController(RobotPtr robot, ModuleProgramSetup setup, TransportSettings transport = {});
  ~HormoneController() override;

  void communicate(long step, const ControlTick& tick, const RobotSensors& sensors) override;
  void jointTargets(const ControlTick& tick, const RobotSensors& sensors, std::span<double> degrees) override;
  void deliver(long step) override;
  std::optional<double> ownCommunicationPeriod() const override;  // concurrent: the transport's t_comm

  Protocol protocol() const { return setup_.protocol; }
  size_t moduleCount() const { return programs_.size(); }
  ModuleStatus status(size_t module) const { return programs_.at(module)->status(); }
  const ModuleProgram& program(size_t module) const { return *programs_.at(module); }
  std::vector<ModuleStatus> statuses() const override;
  // Called for every hormone that reaches a module.
  void onDelivery(std::function<void(const DeliveredHormone&)> trace);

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
  std::size_t maxPayloadBytes() const;

  // Concurrent mode: runs every module communication due up to `time` (s); the lock-step mode
  // ignores it (the runner calls communicate and deliver). Dry runs call it with sensors {}.
  void advanceTo(double time, const RobotSensors& sensors);
  bool concurrent() const { return concurrent_ != nullptr; }
  // Concurrent mode: the step (of an exact clock) in which the module first had its key.
  std::optional<long> keyStep(size_t module) const;
  const TransportSettings& transport() const;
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
  const Wiring& wiring() const override;

 private:
  ModuleSensors sensorsOf(size_t module, const RobotSensors& sensors) const;
  void noteProgress(size_t module, double time);  // after it communicated: has it its ID, key, parameters

  class ModuleThreads;
  std::unique_ptr<ModuleThreads> threads_;

  RobotPtr robot_;  // the physical robot as built; programs never see it
  ModuleProgramSetup setup_;
  std::unique_ptr<HormoneLinks> links_;              // what is bolted now, for delivering hormones
  std::unique_ptr<ConcurrentTransport> concurrent_;  // null: lock step
  std::vector<std::unique_ptr<ModuleProgram>> programs_;
  std::vector<ModulePorts> ports_;
  std::optional<long> localIdsKnown_;
  bool allHaveParameters_ = false;  // set after a communication step; parameters change only there
  std::optional<double> parametersComplete_;
  long step_ = 0;
  std::vector<std::optional<FailureMode>> failure_;
  std::vector<double> frozenAngle_;
  std::vector<bool> reoriented_;                   // attached after the start: the IMU reads what the wiring says
  std::vector<std::optional<double>> startPhase_;  // radians: each module's power-on oscillator phase
  double lastCommunication_ = 0;                   // lock-step: the time of the last communication
  // Concurrent mode: when each module first had its local ID, its key, its parameters.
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

}  // namespace hormodular
