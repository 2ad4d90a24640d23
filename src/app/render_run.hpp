// SPDX-License-Identifier: GPL-3.0-or-later
// `render`: a run drawn offscreen to a video, a PNG folder or a gait strip — for the CLI and the
// Python module alike.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "app/run_request.hpp"
#include "hormodular/sim/mjcf.hpp"
#include "hormodular/viz/render.hpp"

namespace hormodular::app {

struct RenderRequest {
  RunRequest run;
  std::string output;  // FILE.mp4, FILE.gif, a folder (PNG frames), or FILE.png / FILE.jpg with strip
  int width = 640, height = 480;
  double fps = 30;
  int strip = 0;  // > 0: this many frames of the last gait period side by side
  bool shadows = false;
  double cameraDistance = RenderOptions{}.cameraDistance;
  // The module's printed parts to draw instead of its boxes (nullopt: boxes).
  std::function<std::optional<ModuleMeshes>(const SimulationSettings&)> meshes;
  std::function<void(size_t done, size_t total)> progress;
};

struct RenderOutcome {
  RenderResult result;
  std::string note;  // why the modules held still or ran the default gait, when they did
};

// Checks the request (size, fps, output), runs and renders it. Notes go to `notes`.
RenderOutcome renderToFile(const RenderRequest& request, Diagnostics* notes);

}  // namespace hormodular::app
