// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/robot/runner.hpp"

#include <cmath>

#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular {

OpenLoopController::OpenLoopController(const Genotype& genotype, const GaitModelPtr& model) {
  for (const auto& p : genotype.modules) oscillators_.push_back(model->make(p, genotype.frequency));
}

void OpenLoopController::jointTargets(const ControlTick& tick, const RobotSensors&, std::span<double> degrees) {
  for (size_t i = 0; i < oscillators_.size(); ++i) degrees[i] = oscillators_[i]->advance(tick.time);
}

namespace {
long wholeMultiple(double value, double unit, const char* what) {
  const double ratio = value / unit;
  const double rounded = std::round(ratio);
  // Step counts are integers: a count no long holds exactly is an error, never a wrapped number.
  constexpr double kMostSteps = 1e15;
  if (!std::isfinite(value) || !std::isfinite(ratio) || rounded > kMostSteps)
    throw Error(std::string(what) + " " + formatNumber(value) + " s is not a number of control periods (" +
                formatNumber(unit) + " s) this program can count (at most 1e15)");
  if (rounded < 1 || std::abs(ratio - rounded) > 1e-6 * rounded)
    throw Error(std::string(what) + " " + formatNumber(value) + " s is not a whole multiple of the control period " +
                formatNumber(unit) + " s");
  return static_cast<long>(rounded);
}
}  // namespace

ControlLoop::ControlLoop(RobotBackend& robot, RobotController& controller, const RunOptions& options)
    : robot_(robot),
      controller_(controller),
      options_(options),
      controlPeriod_(options.controlPeriodFor(robot.stepPeriod())) {
  if (!(options.duration > 0) || !std::isfinite(options.duration))
    throw Error("the run time must be positive, got " + formatNumber(options.duration) + " s");
  if (!(controlPeriod_ > 0) || !std::isfinite(controlPeriod_)) throw Error("the control period must be positive");
  if (!std::isfinite(options.samplePeriod) || options.samplePeriod < 0)
    throw Error("the sample period must be 0 (none) or positive, got " + formatNumber(options.samplePeriod) + " s");
  totalSteps_ = wholeMultiple(options.duration, controlPeriod_, "the run time");
  stepsPerComm_ = wholeMultiple(options.communicationPeriod, controlPeriod_, "the communication period");
  if (const auto own = controller.ownCommunicationPeriod();
      own && std::abs(*own - options.communicationPeriod) > 1e-9 * *own)
    throw Error("the run's communication period " + formatNumber(options.communicationPeriod) +
                " s is not the one the modules keep on their own clocks, " + formatNumber(*own) +
                " s (RunOptions::communicationPeriod and TransportSettings::commPeriod must agree)");
  stepsPerSample_ =
      options.samplePeriod > 0 ? wholeMultiple(options.samplePeriod, controlPeriod_, "the sample period") : 0;
  targets_.assign(static_cast<size_t>(robot.jointCount()), 0.0);
  jointAngles_.assign(static_cast<size_t>(robot.jointCount()), 0.0);
  imu_ = readImu(robot.modulePoses(), {}, options.imu);  // the real robot has none: controllers use the file's
  motion_.assign(static_cast<size_t>(robot.jointCount()), ModuleMotion{});
  liveMotion_ = robot.readMotion(motion_);
  noiseState_ = options.imu.seed ^ 0x4c697665496d7521ULL;  // a stream of its own: the start readings stay
  start_ = robot.time();
  if (stepsPerSample_ && options_.sample) options_.sample(0.0, robot_);
}

void ControlLoop::step() {
  const long k = step_;
  const double t = static_cast<double>(k) * controlPeriod_;  // integer ticks: no drift
  const bool communicationStep = k % stepsPerComm_ == 0;
  const long commIndex = k / stepsPerComm_;
  robot_.readJointAngles(jointAngles_);
  if (liveMotion_) {
    robot_.readMotion(motion_);
    if (options_.imu.noiseDeg > 0)
      for (auto& m : motion_) addImuNoise(m, noiseState_, options_.imu.noiseDeg);
  }
  const RobotSensors sensors{jointAngles_, imu_,
                             liveMotion_ ? std::span<const ModuleMotion>(motion_) : std::span<const ModuleMotion>()};
  const ControlTick tick{k, t, controlPeriod_};
  if (communicationStep) controller_.communicate(commIndex, tick, sensors);
  controller_.jointTargets(tick, sensors, targets_);
  robot_.setJointTargets(targets_);
  if (communicationStep) {
    controller_.deliver(commIndex);
    ++communicationSteps_;
  }
  if (options_.afterControlStep) options_.afterControlStep(tick);
  robot_.advance(controlPeriod_);
  ++step_;
  if (stepsPerSample_ && options_.sample && step_ % stepsPerSample_ == 0)
    options_.sample(robot_.time() - start_, robot_);
}

RunResult ControlLoop::result() const {
  RunResult result;
  result.controlSteps = step_;
  result.communicationSteps = communicationSteps_;
  result.simulatedTime = time();
  result.distance = robot_.distanceTravelled();
  result.climb = robot_.heightGained();
  if (result.distance && result.simulatedTime > 0) result.speed = *result.distance / result.simulatedTime;
  if (const auto centre = robot_.centreStartAndNow(); centre && result.simulatedTime > 0)
    result.measures = RunMeasures{result.simulatedTime, (*centre)[0], (*centre)[1], robot_.work()};
  return result;
}

RunResult runController(RobotBackend& robot, RobotController& controller, const RunOptions& options) {
  ControlLoop loop(robot, controller, options);
  while (!loop.done()) loop.step();
  return loop.result();
}

}  // namespace hormodular
