// SPDX-License-Identifier: GPL-3.0-or-later
// Offscreen rendering of a running simulation: EGL surfaceless by default, OSMesa as fallback.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/files.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/sim/mujoco_backend.hpp"

struct mjvScene_;

namespace hormodular {

using Rgba = std::array<float, 4>;

// Colours for renders and the viewer: by role with the hormone controller (grey before discovery).
Rgba roleColour(const std::string& role);

// Recolours the modules of a MuJoCo scene (after mjv_updateScene), by module index; the body half a
// shade darker than the head half so the hinge stays visible. Used by renders and the viewer.
class ModuleColouring {
 public:
  explicit ModuleColouring(const MujocoModel& model);
  void apply(mjvScene_* scene, const std::vector<Rgba>& moduleColours) const;

 private:
  struct GeomOwner {
    int module = -1;
    bool bodyHalf = false;
  };
  std::vector<GeomOwner> owners_;  // by geom id
};

struct RenderOptions {
  int width = 640;
  int height = 480;
  double cameraDistance = 0.6;   // m from the robot's centre
  double cameraAzimuth = 135;    // degrees
  double cameraElevation = -30;  // degrees
  bool shadows = false;          // ~3x slower in software GL
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // rows top to bottom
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
  const std::string& backend() const { return backend_; }  // "EGL" or "OSMesa"

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string backend_;
};

class FfmpegEncoder;

// Frames piped into ffmpeg: .mp4, .gif, or a folder (PNG frames). The output appears only when
// complete (an OutputFile / OutputFolder: written under a temporary name, then renamed); an existing
// folder is replaced only when it holds nothing but an earlier render's frames.
class VideoWriter {
 public:
  VideoWriter(const std::string& output, int width, int height, double fps);
  ~VideoWriter();
  void add(const Image& frame);
  void finish();  // throws Error when ffmpeg failed

 private:
  std::string output_;
  int width_, height_;
  std::optional<OutputFile> file_;
  std::optional<OutputFolder> folder_;
  std::unique_ptr<FfmpegEncoder> encoder_;
};

// Throws Error before any work when `output` cannot be a video of this size (extension, an .mp4 of
// odd size); returns the extension ("" for a PNG folder).
std::string checkVideoOutput(const std::string& output, int width, int height);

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

// Writes images side by side as one PNG (through ffmpeg).
void writeStrip(const std::vector<Image>& frames, const std::string& output);
void writeStrip(const std::vector<Image>& frames, OutputFile& output);
bool commandAvailable(const std::string& command);

}  // namespace hormodular
