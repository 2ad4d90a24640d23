// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/sim/scenario_recording.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>

#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular {

namespace {

double framePeriod(double controlPeriod) {
  const long stepsPerFrame = std::max(1L, std::lround(1.0 / (kRecordingFrameRate * controlPeriod)));
  return static_cast<double>(stepsPerFrame) * controlPeriod;
}

std::string megabytes(double bytes) {
  return formatNumber(std::round(bytes / 1e5) / 10) + " MB";
}

}  // namespace

double recordedFrameBytes(const MujocoModel& model) {
  const double vectorOverhead = 3 * sizeof(void*);
  return static_cast<double>(sizeof(RecordedFrame)) + 2 * vectorOverhead +
         static_cast<double>(model.model()->nq) * sizeof(double) +
         static_cast<double>(model.robot().moduleCount()) * sizeof(std::array<float, 4>);
}

void checkRecordingSize(const MujocoModel& model, double duration, double controlPeriod) {
  const double period = framePeriod(controlPeriod);
  const double perFrame = recordedFrameBytes(model);
  const double bytes = (std::floor(duration / period) + 2) * perFrame;
  if (bytes <= kMaxRecordingBytes) return;
  const double longest = std::floor((kMaxRecordingBytes / perFrame - 2) * period);
  throw Error("--time " + formatNumber(duration) + " s: a recorded scenario of this robot keeps " + megabytes(bytes) +
              " (every frame, " + formatNumber(kRecordingFrameRate) + " a simulated second, for restart); at most " +
              formatNumber(longest) + " s (" + megabytes(kMaxRecordingBytes) + ")");
}

ScenarioRecorder::ScenarioRecorder(MujocoModelPtr model, ScenarioTarget& controller, const Scenario& scenario,
                                   RunOptions options, const GaitLibrary* gaits, Colours colours, double leadSeconds)
    : model_(std::move(model)), colours_(std::move(colours)) {
  const double controlPeriod = options.controlPeriodFor(model_->settings().timestep);
  checkRecordingSize(*model_, options.duration, controlPeriod);
  period_ = framePeriod(controlPeriod);
  leadFrames_ = std::max<size_t>(1, static_cast<size_t>(std::ceil(leadSeconds / period_)));
  thread_ = std::thread([this, &controller, &scenario, options, gaits]() mutable {
    try {
      MujocoSimulation simulation(model_);
      options.samplePeriod = period_;
      options.sample = [this, &simulation](double, const RobotBackend&) { record(simulation); };
      runScenario(simulation, controller, scenario, options, gaits);
    } catch (const Stopped&) {
    } catch (...) {
      std::lock_guard guard(lock_);
      failure_ = std::current_exception();
    }
    std::lock_guard guard(lock_);
    complete_ = true;
    changed_.notify_all();
  });
}

ScenarioRecorder::~ScenarioRecorder() {
  {
    std::lock_guard guard(lock_);
    stop_ = true;
    changed_.notify_all();
  }
  thread_.join();
}

void ScenarioRecorder::record(MujocoSimulation& simulation) {
  RecordedFrame frame;
  const mjData* d = simulation.data();
  frame.qpos.assign(d->qpos, d->qpos + model_->model()->nq);
  if (colours_) frame.colours = colours_();
  frame.distance = simulation.distanceTravelled().value_or(0);
  std::unique_lock guard(lock_);
  frames_.push_back(std::move(frame));
  changed_.notify_all();
  changed_.wait(guard, [this] { return stop_ || frames_.size() < allowedLocked(); });
  if (stop_) throw Stopped{};
}

size_t ScenarioRecorder::recorded() const {
  std::lock_guard guard(lock_);
  if (failure_) std::rethrow_exception(failure_);
  return frames_.size();
}

bool ScenarioRecorder::complete() const {
  std::lock_guard guard(lock_);
  if (failure_) std::rethrow_exception(failure_);
  return complete_;
}

RecordedFrame ScenarioRecorder::frame(size_t index) const {
  std::lock_guard guard(lock_);
  return frames_.at(index);
}

void ScenarioRecorder::watching(size_t index) {
  std::lock_guard guard(lock_);
  if (index <= watched_) return;
  watched_ = index;
  changed_.notify_all();
}

size_t ScenarioRecorder::waitFor(size_t frames) const {
  std::unique_lock guard(lock_);
  changed_.wait(guard, [&] { return complete_ || frames_.size() >= std::min(frames, allowedLocked()); });
  if (failure_) std::rethrow_exception(failure_);
  return frames_.size();
}

}  // namespace hormodular
