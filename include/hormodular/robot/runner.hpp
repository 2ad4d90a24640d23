// SPDX-License-Identifier: GPL-3.0-or-later
// The thesis' control loop (thesis Fig. 3.4) over any robot backend.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "hormodular/gait/gait_model.hpp"
#include "hormodular/gait/genotype.hpp"
#include "hormodular/robot/backend.hpp"
#include "hormodular/robot/fitness.hpp"
#include "hormodular/robot/sensors.hpp"
#include "hormodular/robot/timing.hpp"

namespace hormodular {

// What the runner drives: all module controllers of a robot, run phase by phase.
class RobotController {
 public:
  virtual ~RobotController() = default;
  // Every communication period (step = 0, 1, 2, …): process hormones and set parameters.
  virtual void communicate(long step, const ControlTick& tick, const RobotSensors& sensors) {
    (void)step;
    (void)tick;
    (void)sensors;
  }
  // Every control period: the joint targets (degrees, by module index).
  virtual void jointTargets(const ControlTick& tick, const RobotSensors& sensors, std::span<double> degrees) = 0;
  // After the joints are updated in a communication step: deliver the hormones.
  virtual void deliver(long step) { (void)step; }
  // The period (s) at which the controller's modules communicate on clocks of their own (the
  // concurrent hormone transport's t_comm, the module firmware's 100 ms); nullopt when they
  // communicate when the run calls communicate(). A run must then communicate at the same period.
  virtual std::optional<double> ownCommunicationPeriod() const { return std::nullopt; }
};

// One oscillator per module with parameters given by module index.
class OpenLoopController final : public RobotController {
 public:
  explicit OpenLoopController(const Genotype& genotype, const GaitModelPtr& model = defaultGaitModel());
  void jointTargets(const ControlTick& tick, const RobotSensors& sensors, std::span<double> degrees) override;

 private:
  std::vector<std::unique_ptr<Oscillator>> oscillators_;
};

struct RunOptions {
  double duration = 30.0;  // s
  // s, t_step: oscillators update and targets go to the backend. Unset: the backend's own step
  // (RobotBackend::stepPeriod(): MuJoCo's timestep, the board's update period).
  std::optional<double> controlPeriod;
  double communicationPeriod = kDefaultCommunicationPeriod;  // s, t_comm; a whole multiple of the control period
  double samplePeriod = 0;  // s, > 0: call `sample` this often (and at the start and end)
  ImuSettings imu;          // how the simulated IMUs read at the start
  std::function<void(double time, const RobotBackend&)> sample;
  std::function<void(const ControlTick&)> afterControlStep;  // reports that watch the controller

  // The control period on a backend whose own step is `backendStep` (s).
  double controlPeriodFor(double backendStep) const { return controlPeriod.value_or(backendStep); }
};

struct RunResult {
  double simulatedTime = 0;
  long controlSteps = 0;
  long communicationSteps = 0;
  std::optional<double> distance;       // m
  std::optional<double> speed;          // m/s: distance / simulated time (docs/spec.md §6 fitness)
  std::optional<double> climb;          // m: height gained by the centre
  std::optional<RunMeasures> measures;  // where the centre started and ended (for a fitness)
};

// The loop one control step at a time (for viewers); runController() runs it to the end.
class ControlLoop {
 public:
  // Throws Error for a duration <= 0 or periods that do not fit together.
  ControlLoop(RobotBackend& robot, RobotController& controller, const RunOptions& options);
  bool done() const { return step_ >= totalSteps_; }
  void step();
  double time() const { return static_cast<double>(step_) * controlPeriod_; }
  RunResult result() const;

 private:
  RobotBackend& robot_;
  RobotController& controller_;
  RunOptions options_;
  double controlPeriod_ = 0;  // s, options_.controlPeriod or the backend's step
  long totalSteps_ = 0, stepsPerComm_ = 0, stepsPerSample_ = 0;
  long step_ = 0, communicationSteps_ = 0;
  double start_ = 0;
  std::vector<double> targets_;
  std::vector<double> jointAngles_;
  std::vector<ImuReading> imu_;
  std::vector<ModuleMotion> motion_;
  bool liveMotion_ = false;
  std::uint64_t noiseState_ = 0;
};

RunResult runController(RobotBackend& robot, RobotController& controller, const RunOptions& options);

}  // namespace hormodular
