// SPDX-License-Identifier: GPL-3.0-or-later
#include <unistd.h>

#include <cmath>
#include <iostream>
#include <regex>

#include "app/render_run.hpp"
#include "cli/commands.hpp"
#include "cli/mesh_options.hpp"
#include "cli/number_option.hpp"
#include "cli/run_options.hpp"
#include "hormodular/numbers.hpp"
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
  RenderRequest request;
  request.run = args.run;
  request.output = args.output;
  request.width = width;
  request.height = height;
  request.fps = args.fps;
  request.strip = args.strip;
  request.shadows = args.shadows;
  request.cameraDistance = args.cameraDistance;
  const MeshCli meshes = args.meshes;
  request.meshes = [meshes](const SimulationSettings& settings) { return meshes.load(settings); };
  const bool tty = ::isatty(2);
  request.progress = [tty](size_t done, size_t total) {
    if (tty && (done % 10 == 0 || done == total))
      std::cerr << "\r\033[Krendering frame " << done << "/" << total << std::flush;
  };
  const RenderOutcome outcome = printingNotes([&](Diagnostics* notes) { return renderToFile(request, notes); });
  if (tty) std::cerr << "\n";
  if (!outcome.note.empty()) std::cerr << "note: " << outcome.note << "\n";
  std::cout << "wrote " << args.output << " (" << outcome.result.frames
            << (args.strip ? " frames side by side, " : " frames, ") << width << "x" << height << ", "
            << outcome.result.backend << ")\n";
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
  addNumberOption(sub, options::fps(), args->fps);
  addNumberOption(sub, options::strip(), args->strip);
  sub->add_flag("--shadows", args->shadows, "Render shadows (slower in software OpenGL)");
  addNumberOption(sub, options::cameraDistance(), args->cameraDistance,
                  " (default " + formatNumber(args->cameraDistance) + ")");
  args->meshes.addTo(sub);
  sub->add_option("--scenario", args->run.scenario,
                  "Timed events as for simulate: a detached part falls away, colours change as modules re-discover")
      ->check(existingFile());
  sub->callback([args] { render(*args); });
}

}  // namespace hormodular::cli
