// SPDX-License-Identifier: GPL-3.0-or-later
#include "app/render_run.hpp"

#include "app/run_setup.hpp"
#include "hormodular/sim/scenario_run.hpp"

namespace hormodular::app {

RenderOutcome renderToFile(const RenderRequest& request, Diagnostics* notes) {
  const OptionStyle style = request.run.style;
  const std::string size = std::to_string(request.width) + "x" + std::to_string(request.height);
  if (request.width < 16 || request.height < 16 || request.width > 8192 || request.height > 8192)
    throw Error(spelled("--size", style) + " " + size + ": each side must be 16..8192 pixels");
  options::fps().check(request.fps, style);
  options::strip().check(request.strip, style);
  options::cameraDistance().check(request.cameraDistance, style);
  if (request.strip == 0)
    checkVideoOutput(request.output, request.width, request.height, spelled("--size", style));
  else
    checkStripOutput(request.output);
  PreparedRun prepared = prepareRun(request.run, notes);
  refuseOutputOverInput(prepared, request.output);
  RenderOutcome outcome;
  outcome.note = prepared.unrecognisedMessage();
  const RobotDescription& robot = *prepared.loaded.robot;
  const auto meshes = request.meshes ? request.meshes(prepared.settings) : std::nullopt;
  const auto model = prepared.scenario
                         ? MujocoModel::build(prepared.loaded.robot, prepared.settings, initialContactCapacity(robot),
                                              meshes, scenarioBolts(*prepared.scenario, robot))
                         : MujocoModel::build(prepared.loaded.robot, prepared.settings, meshes);
  RenderJob job;
  job.view.width = request.width;
  job.view.height = request.height;
  job.view.shadows = request.shadows;
  job.view.gl = glBackendFromEnvironment();
  job.view.cameraDistance = request.cameraDistance;
  job.fps = request.fps;
  job.strip = request.strip;
  job.gaitFrequency = prepared.gaitFrequency;
  job.colours = [&prepared] { return prepared.moduleColours(); };
  job.progress = request.progress;
  if (prepared.scenario)
    job.run = [&prepared](MujocoSimulation& simulation, const RunOptions& options) {
      runScenario(simulation, *prepared.scenarioTarget, *prepared.scenario, options, prepared.gaits.get());
    };
  outcome.result = renderRun(model, *prepared.controller, prepared.options, job, request.output);
  return outcome;
}

}  // namespace hormodular::app
