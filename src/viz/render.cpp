// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/viz/render.hpp"

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <optional>

#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"
#include "viz/gl_context.hpp"
#include "viz/video.hpp"

namespace hormodular {

namespace {

const RenderOptions& checkedFrameSize(const RenderOptions& options) {
  if (options.width < 16 || options.height < 16 || options.width > 8192 || options.height > 8192)
    throw Error("frame size " + std::to_string(options.width) + "x" + std::to_string(options.height) +
                " is out of range (16..8192)");
  return options;
}

// Our own copy of the model: MuJoCo sizes the offscreen buffer from the model when the GPU context
// is made.
mjModel* drawnCopy(const MujocoModel& model, const RenderOptions& options) {
  mjModel* copy = mj_copyModel(nullptr, model.model());
  copy->vis.global.offwidth = options.width;
  copy->vis.global.offheight = options.height;
  if (!options.shadows) copy->vis.quality.shadowsize = 0;
  return copy;
}

}  // namespace

struct OffscreenRenderer::Impl {
  Impl(const MujocoModel& model, const RenderOptions& options)
      : context(checkedFrameSize(options).width, options.height, options.gl),
        drawn(drawnCopy(model, options), [](mjModel* m) { mj_deleteModel(m); }),
        scene(model, drawn.get(), SceneOptions{options.shadows, false, mjFONTSCALE_100}),
        options(options) {}
  OffscreenGlContext context;
  std::unique_ptr<mjModel, void (*)(mjModel*)> drawn;  // a copy of the model: its offscreen size is the frame size
  RobotScene scene;
  RenderOptions options;
};

OffscreenRenderer::OffscreenRenderer(const MujocoModel& model, RenderOptions options)
    : impl_(std::make_unique<Impl>(model, options)) {
  RobotScene& scene = impl_->scene;
  mjr_setBuffer(mjFB_OFFSCREEN, scene.gl());
  if (scene.gl()->currentBuffer != mjFB_OFFSCREEN) throw Error("the OpenGL context has no offscreen buffer");
  mjvCamera& camera = *scene.camera();
  camera.type = mjCAMERA_FREE;  // its look-at point is put on the robot's centre each frame
  camera.distance = options.cameraDistance;
  camera.azimuth = options.cameraAzimuth;
  camera.elevation = options.cameraElevation;
}

OffscreenRenderer::~OffscreenRenderer() = default;

const std::string& OffscreenRenderer::backend() const {
  return impl_->context.backend();
}

Image OffscreenRenderer::render(const MujocoSimulation& simulation, const std::vector<Rgba>& moduleColours) {
  RobotScene& scene = impl_->scene;
  const RenderOptions& options = impl_->options;
  const auto centre = simulation.centre();
  for (int k = 0; k < 3; ++k) scene.camera()->lookat[k] = centre[static_cast<size_t>(k)];
  scene.update(simulation.data(), moduleColours);
  scene.draw(options.width, options.height);
  Image image;
  image.width = options.width;
  image.height = options.height;
  std::vector<std::uint8_t> bottomUp(static_cast<size_t>(image.width) * image.height * 3);
  mjr_readPixels(bottomUp.data(), nullptr, mjrRect{0, 0, image.width, image.height}, scene.gl());
  image.rgb.resize(bottomUp.size());
  const size_t row = static_cast<size_t>(image.width) * 3;
  for (int y = 0; y < image.height; ++y)
    std::memcpy(image.rgb.data() + static_cast<size_t>(y) * row,
                bottomUp.data() + static_cast<size_t>(image.height - 1 - y) * row, row);
  return image;
}

RenderResult renderRun(const MujocoModelPtr& model, RobotController& controller, RunOptions run, const RenderJob& job,
                       const std::string& output) {
  if (job.strip < 0 || job.strip > 64) throw Error("a strip takes 1..64 frames");
  std::vector<double> times;
  if (job.strip > 0) {
    if (!(job.gaitFrequency > 0))
      throw Error(
          "a strip shows the last gait period, but no gait of a known frequency runs here (a controller or module "
          "program of your own, or modules that hold still): render a video, or give a gait");
    const double period = 1.0 / job.gaitFrequency;
    if (period > run.duration)
      throw Error("a strip shows the last gait period (" + formatNumber(std::round(period * 1000) / 1000) +
                  " s): the run must last at least one gait period, not " + formatNumber(run.duration) + " s");
    for (int k = 0; k < job.strip; ++k) times.push_back(run.duration - period + period * k / job.strip);
  } else {
    checkVideoFps(job.fps);
    for (long k = 0; static_cast<double>(k) / job.fps <= run.duration + 1e-9; ++k)
      times.push_back(static_cast<double>(k) / job.fps);
  }
  std::optional<OutputFile> stripFile;
  if (job.strip > 0) {
    checkStripOutput(output);
    stripFile.emplace(output);
  }
  MujocoSimulation simulation(model);
  OffscreenRenderer renderer(*model, job.view);
  std::optional<VideoWriter> video;
  if (job.strip == 0) video.emplace(output, job.view.width, job.view.height, job.fps);
  std::vector<Image> stripFrames;
  size_t next = 0;
  const double controlPeriod = run.controlPeriodFor(simulation.stepPeriod());
  const double tolerance = 0.5 * controlPeriod;
  run.samplePeriod = controlPeriod;
  run.sample = [&](double t, const RobotBackend&) {
    while (next < times.size() && t + tolerance >= times[next]) {
      const Image frame = renderer.render(simulation, job.colours ? job.colours() : std::vector<Rgba>{});
      if (video)
        video->add(frame);
      else
        stripFrames.push_back(frame);
      ++next;
      if (job.progress) job.progress(next, times.size());
    }
  };
  if (job.run)
    job.run(simulation, run);
  else
    runController(simulation, controller, run);
  if (video)
    video->finish();
  else
    writeStrip(stripFrames, *stripFile);
  return {next, renderer.backend()};
}

}  // namespace hormodular
