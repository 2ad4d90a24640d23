// SPDX-License-Identifier: GPL-3.0-or-later
// A scenario run recorded for playback while it is watched (`view --scenario`): its events rebuild
// the wiring and switch welds in the simulation's own model, so a viewer plays back the recorded
// poses instead of stepping the physics itself. The run goes on a thread of its own, at most a few
// simulated seconds ahead of the frame shown, so the window opens at once; every frame is kept
// (restart plays the run again from the start), which bounds --time (kMaxRecordingBytes).
#pragma once

#include <array>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "hormodular/sim/scenario_run.hpp"

namespace hormodular {

struct RecordedFrame {
  std::vector<double> qpos;
  std::vector<std::array<float, 4>> colours;  // per module
  double distance = 0;                        // m, from the start
};

// The most a recording may keep; a longer --time is refused before the run, naming the longest.
inline constexpr double kMaxRecordingBytes = 1024.0 * 1024 * 1024;
// Frames per simulated second a recording takes (the viewer's refresh rate).
inline constexpr double kRecordingFrameRate = 60;

// Bytes one recorded frame of this model keeps (its poses and colours; the vectors' own overhead
// included).
double recordedFrameBytes(const MujocoModel& model);
// Throws Error when recording `duration` s of this model would keep more than kMaxRecordingBytes:
// "--time 100000 s: a recorded scenario of this robot keeps 2.3 GB; at most 46000 s (1 GiB)".
void checkRecordingSize(const MujocoModel& model, double duration, double controlPeriod);

class ScenarioRecorder {
 public:
  using Colours = std::function<std::vector<std::array<float, 4>>()>;
  // Starts the run. `controller`, `scenario` and `gaits` must outlive the recorder; `colours` is
  // called on the recording thread at each frame. `leadSeconds`: how far the run may get ahead of
  // the frame last passed to watching().
  ScenarioRecorder(MujocoModelPtr model, ScenarioTarget& controller, const Scenario& scenario, RunOptions options,
                   const GaitLibrary* gaits, Colours colours, double leadSeconds = 5);
  ~ScenarioRecorder();  // stops the run where it is
  ScenarioRecorder(const ScenarioRecorder&) = delete;
  ScenarioRecorder& operator=(const ScenarioRecorder&) = delete;

  double period() const { return period_; }  // s between frames
  // Frames recorded so far; rethrows the run's error, if it failed.
  size_t recorded() const;
  bool complete() const;
  RecordedFrame frame(size_t index) const;  // index < recorded()
  // The frame being shown: the run may go on until it is leadSeconds ahead of it.
  void watching(size_t index);
  // Blocks until `frames` are recorded, the run is complete or the run is as far ahead as it may
  // go; returns recorded().
  size_t waitFor(size_t frames) const;

 private:
  struct Stopped {};
  void record(MujocoSimulation& simulation);
  size_t allowedLocked() const { return watched_ + leadFrames_; }

  MujocoModelPtr model_;
  Colours colours_;
  double period_ = 0;
  size_t leadFrames_ = 0;
  mutable std::mutex lock_;
  mutable std::condition_variable changed_;
  std::vector<RecordedFrame> frames_;
  size_t watched_ = 0;
  bool complete_ = false, stop_ = false;
  std::exception_ptr failure_;
  std::thread thread_;
};

}  // namespace hormodular
