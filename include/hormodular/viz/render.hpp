// SPDX-License-Identifier: GPL-3.0-or-later
// Offscreen rendering of a running simulation: a GL context (src/viz/gl_context.cpp), the robot's
// scene (scene.hpp, shared with the viewer) and a video sink (src/viz/video.cpp).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/robot/runner.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "hormodular/viz/scene.hpp"

namespace hormodular {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // rows top to bottom
};

enum class GlBackend { Any, Egl, Osmesa, None };  // None: try nothing (for tests of the error path)
// "egl", "osmesa", "none", "" (any); nullopt for anything else.
std::optional<GlBackend> parseGlBackend(const std::string& name);

// The frame rates a video is made at, frames per second. Below 0.01 ffmpeg 5.1's mp4 muxer fails
// on the timestamps (measured: 10^-5 fps "Not yet implemented", 10^-6 "duration is invalid") once
// every frame has been rendered; above 240 is no use for a simulation sampled at its control period.
inline constexpr double kMinVideoFps = 0.01;
inline constexpr double kMaxVideoFps = 240;
// "--fps must be in [0.01, 240] (frames per second)": checked before any work.
void checkVideoFps(double fps);

// Throws Error before any work when `output` cannot be a video of this size (extension, an .mp4 of
// odd size); returns the extension ("" for a PNG folder).
std::string checkVideoOutput(const std::string& output, int width, int height,
                             const std::string& sizeOption = "--size");

// Throws Error before any work when `output` cannot be a strip: an image named FILE.png, FILE.jpg or
// FILE.jpeg (ffmpeg picks the format by the extension), never standard output.
void checkStripOutput(const std::string& output);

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
  const std::string& backend() const;  // "EGL" or "OSMesa"

 private:
  struct Impl;  // the GL context, the drawn model, the scene
  std::unique_ptr<Impl> impl_;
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
