// SPDX-License-Identifier: GPL-3.0-or-later
#include <unistd.h>

#include <cmath>
#include <iostream>
#include <regex>

#include "cli/commands.hpp"
#include "cli/mesh_options.hpp"
#include "cli/number_option.hpp"
#include "cli/run_setup.hpp"
#include "hormodular/sim/scenario_run.hpp"
#include "hormodular/viz/render.hpp"

namespace hormodular::cli {

namespace {

struct RenderArgs {
  RunCli run;
  MeshCli meshes;
  std::string output;
  std::string size = "640x480";
  double fps = 30;
  int strip = 0;
  bool shadows = false;
  double cameraDistance = RenderOptions{}.cameraDistance;
};

std::pair<int, int> parseSize(const std::string& text) {
  std::smatch m;
  if (!std::regex_match(text, m, std::regex("([0-9]{1,5})x([0-9]{1,5})")))
    throw Error("--size must look like 640x480, got \"" + text + "\"");
  return {std::stoi(m[1]), std::stoi(m[2])};
}

void render(const RenderArgs& args) {
  const auto [width, height] = parseSize(args.size);
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw Error("--size " + args.size + ": each side must be 16..8192 pixels");
  if (args.strip == 0)
    checkVideoOutput(args.output, width, height);
  else
    checkStripOutput(args.output);
  PreparedRun prepared = prepareRun(args.run);
  refuseOutputOverInput(prepared, args.output);
  if (!prepared.unrecognisedMessage().empty()) std::cerr << "note: " << prepared.unrecognisedMessage() << "\n";
  const RobotDescription& robot = *prepared.loaded.robot;
  const auto model =
      prepared.scenario
          ? MujocoModel::build(prepared.loaded.robot, prepared.settings, initialContactCapacity(robot),
                               args.meshes.load(prepared.settings), scenarioBolts(*prepared.scenario, robot))
          : MujocoModel::build(prepared.loaded.robot, prepared.settings, args.meshes.load(prepared.settings));
  RenderJob job;
  job.view.width = width;
  job.view.height = height;
  job.view.shadows = args.shadows;
  job.view.gl = glBackendFromEnvironment();
  job.view.cameraDistance = args.cameraDistance;
  job.fps = args.fps;
  job.strip = args.strip;
  job.gaitFrequency = prepared.gaitFrequency;
  job.colours = [&prepared] { return prepared.moduleColours(); };
  const bool tty = ::isatty(2);
  job.progress = [tty](size_t done, size_t total) {
    if (tty && (done % 10 == 0 || done == total))
      std::cerr << "\r\033[Krendering frame " << done << "/" << total << std::flush;
  };
  if (prepared.scenario)
    job.run = [&prepared](MujocoSimulation& simulation, const RunOptions& options) {
      runScenario(simulation, *prepared.hormones, *prepared.scenario, options, prepared.gaits.get());
    };
  const RenderResult result = renderRun(model, *prepared.controller, prepared.options, job, args.output);
  if (tty) std::cerr << "\n";
  std::cout << "wrote " << args.output << " (" << result.frames << (args.strip ? " frames side by side, " : " frames, ")
            << width << "x" << height << ", " << result.backend << ")\n";
}

}  // namespace

void registerRenderCommand(CLI::App& app) {
  auto* sub =
      app.add_subcommand("render", "Render a simulation offscreen to a video (.mp4, .gif, PNG folder) or a gait strip");
  sub->footer(
      "Works without a display (EGL surfaceless, OSMesa as fallback); frames are piped to ffmpeg.\n"
      "With the hormone controller modules are coloured by role: head red, shoulder purple, limb blue,\n"
      "leg green, grey until a module has its parameters.\n"
      "  hormodular render robots/multidof-7-tripod.xml --time 10 -o tripod.mp4\n"
      "  hormodular render robots/multidof-7-tripod.xml --strip 6 -o strip.png");
  auto args = std::make_shared<RenderArgs>();
  args->run.addTo(sub, 10.0);
  sub->add_option("-o,--output", args->output,
                  "Output: FILE.mp4, FILE.gif, a folder (PNG frames), or FILE.png / FILE.jpg with --strip")
      ->required();
  sub->add_option("--size", args->size, "Frame size WxH (default 640x480)");
  addNumberOption(sub, "--fps", args->fps, NumberRule::between(kMinVideoFps, kMaxVideoFps, " frames per second"),
                  "Frames per second (default 30)");
  addNumberOption(sub, "--strip", args->strip, NumberRule::wholeBetween(0, 64),
                  "Instead of a video: N frames of the last gait period side by side");
  sub->add_flag("--shadows", args->shadows, "Render shadows (slower in software OpenGL)");
  addNumberOption(sub, "--camera-distance", args->cameraDistance, NumberRule::positive(100),
                  "Camera distance from the robot's centre, m (default " + formatNumber(args->cameraDistance) + ")");
  args->meshes.addTo(sub);
  sub->add_option("--scenario", args->run.scenario,
                  "Timed events as for simulate: a detached part falls away, colours change as modules re-discover")
      ->check(CLI::ExistingFile);
  sub->callback([args] { render(*args); });
}

}  // namespace hormodular::cli
