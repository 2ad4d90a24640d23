// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/robot/runner.hpp"

#include <cmath>

#include "hormodular/files.hpp"

namespace hormodular {

OpenLoopController::OpenLoopController(const Genotype& genotype) {
  for (const auto& p : genotype.modules) oscillators_.emplace_back(p, genotype.frequency);
}

void OpenLoopController::jointTargets(double t, std::span<double> degrees) {
  for (size_t i = 0; i < oscillators_.size(); ++i) degrees[i] = oscillators_[i].angleAt(t);
}

namespace {
long wholeMultiple(double value, double unit, const char* what) {
  const double ratio = value / unit;
  const double rounded = std::round(ratio);
  if (rounded < 1 || std::abs(ratio - rounded) > 1e-6 * rounded)
    throw Error(std::string(what) + " " + formatNumber(value) + " s is not a whole multiple of the control period " +
                formatNumber(unit) + " s");
  return static_cast<long>(rounded);
}
}  // namespace

RunResult runController(RobotBackend& robot, RobotController& controller, const RunOptions& options) {
  if (!(options.duration > 0) || !std::isfinite(options.duration))
    throw Error("the run time must be positive, got " + formatNumber(options.duration) + " s");
  if (!(options.controlPeriod > 0)) throw Error("the control period must be positive");
  const long totalSteps = wholeMultiple(options.duration, options.controlPeriod, "the run time");
  const long stepsPerComm = wholeMultiple(options.communicationPeriod, options.controlPeriod, "the communication period");
  const long stepsPerSample =
      options.samplePeriod > 0 ? wholeMultiple(options.samplePeriod, options.controlPeriod, "the sample period") : 0;

  std::vector<double> targets(static_cast<size_t>(robot.jointCount()), 0.0);
  const double start = robot.time();
  RunResult result;
  if (stepsPerSample && options.sample) options.sample(0.0, robot);
  for (long k = 0; k < totalSteps; ++k) {
    const double t = static_cast<double>(k) * options.controlPeriod;  // integer ticks: no drift
    const bool communicationStep = k % stepsPerComm == 0;
    const long commIndex = k / stepsPerComm;
    if (communicationStep) controller.communicate(commIndex);
    controller.jointTargets(t, targets);
    robot.setJointTargets(targets);
    if (communicationStep) {
      controller.deliver(commIndex);
      ++result.communicationSteps;
    }
    robot.advance(options.controlPeriod);
    if (stepsPerSample && options.sample && (k + 1) % stepsPerSample == 0) options.sample(robot.time() - start, robot);
  }
  result.controlSteps = totalSteps;
  result.simulatedTime = static_cast<double>(totalSteps) * options.controlPeriod;
  result.distance = robot.distanceTravelled();
  if (result.distance) result.speed = *result.distance / result.simulatedTime;
  return result;
}

}  // namespace hormodular
