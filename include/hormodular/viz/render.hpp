// SPDX-License-Identifier: GPL-3.0-or-later
// Offscreen rendering of a running simulation: a GL context (gl_context.hpp), the robot's scene
// (scene.hpp, shared with the viewer) and a video sink (video.hpp).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hormodular/robot/runner.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "hormodular/viz/gl_context.hpp"
#include "hormodular/viz/scene.hpp"
#include "hormodular/viz/video.hpp"

struct mjModel_;

namespace hormodular {

struct RenderOptions {
  int width = 640;
  int height = 480;
  double cameraDistance = 0.6;    // m from the robot's centre
  double cameraAzimuth = 135;     // degrees
  double cameraElevation = -30;   // degrees
  bool shadows = false;           // ~3x slower in software GL
  GlBackend gl = GlBackend::Any;  // which offscreen OpenGL to use
};

// An offscreen GL context with MuJoCo's renderer. Throws Error when neither EGL nor OSMesa can
// make a context (the message says what was tried).
class OffscreenRenderer {
 public:
  OffscreenRenderer(const MujocoModel& model, RenderOptions options);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // One frame of the simulation, the camera tracking the robot; `moduleColours` (by module index,
  // may be empty) recolours the modules.
  Image render(const MujocoSimulation& simulation, const std::vector<Rgba>& moduleColours = {});
  const std::string& backend() const { return context_.backend(); }  // "EGL" or "OSMesa"

 private:
  OffscreenGlContext context_;
  std::unique_ptr<mjModel_, void (*)(mjModel_*)> drawn_;  // a copy of the model: its offscreen size is the frame size
  RobotScene scene_;
  RenderOptions options_;
};

// Runs `controller` on a fresh simulation of `model` and renders it: a video of the whole run at
// `fps` (output .mp4, .gif or a folder), or with strip > 0 a PNG of `strip` frames spread over the
// last gait period (1 / gaitFrequency). `colours` gives module colours per frame (may be empty).
struct RenderJob {
  RenderOptions view;
  double fps = 30;
  int strip = 0;
  double gaitFrequency = 0;
  std::function<std::vector<Rgba>()> colours;
  std::function<void(size_t done, size_t total)> progress;
  // Runs the controller on the simulation (default: runController); a scenario run goes here.
  std::function<void(MujocoSimulation&, const RunOptions&)> run;
};
struct RenderResult {
  size_t frames = 0;
  std::string backend;
};
RenderResult renderRun(const MujocoModelPtr& model, RobotController& controller, RunOptions run, const RenderJob& job,
                       const std::string& output);

}  // namespace hormodular
