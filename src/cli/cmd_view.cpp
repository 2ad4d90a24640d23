// SPDX-License-Identifier: GPL-3.0-or-later
// The interactive viewer: the simulation live in a GLFW window, with MuJoCo's camera controls.
#include <GLFW/glfw3.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <optional>

#include "cli/commands.hpp"
#include "cli/mesh_options.hpp"
#include "cli/run_options.hpp"
#include "hormodular/sim/scenario_recording.hpp"
#include "hormodular/sim/scenario_run.hpp"
#include "hormodular/viz/render.hpp"

namespace hormodular::cli {

namespace {

struct ViewState {
  RobotScene* scene = nullptr;
  bool paused = false;
  bool restart = false;
  double slowdown = 1.0;
  bool left = false, right = false, middle = false;
  double lastX = 0, lastY = 0;
  const mjModel* model = nullptr;
};

ViewState* stateOf(GLFWwindow* w) {
  return static_cast<ViewState*>(glfwGetWindowUserPointer(w));
}

void onKey(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS) return;
  ViewState& s = *stateOf(w);
  if (key == GLFW_KEY_SPACE) s.paused = !s.paused;
  if (key == GLFW_KEY_BACKSPACE) s.restart = true;
  if (key == GLFW_KEY_S) s.slowdown = s.slowdown == 1.0 ? 4.0 : (s.slowdown == 4.0 ? 16.0 : 1.0);
  if (key == GLFW_KEY_ESCAPE || key == GLFW_KEY_Q) glfwSetWindowShouldClose(w, 1);
}

void onButton(GLFWwindow* w, int, int, int) {
  ViewState& s = *stateOf(w);
  s.left = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  s.right = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
  s.middle = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
  glfwGetCursorPos(w, &s.lastX, &s.lastY);
}

void onMove(GLFWwindow* w, double x, double y) {
  ViewState& s = *stateOf(w);
  if (!s.left && !s.right && !s.middle) return;
  const double dx = x - s.lastX, dy = y - s.lastY;
  s.lastX = x;
  s.lastY = y;
  int width = 1, height = 1;
  glfwGetWindowSize(w, &width, &height);
  const bool shift =
      glfwGetKey(w, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS || glfwGetKey(w, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
  mjtMouse action = s.right ? (shift ? mjMOUSE_MOVE_H : mjMOUSE_MOVE_V)
                            : (s.left ? (shift ? mjMOUSE_ROTATE_H : mjMOUSE_ROTATE_V) : mjMOUSE_ZOOM);
  mjv_moveCamera(s.model, action, dx / height, dy / height, s.scene->scene(), s.scene->camera());
}

void onScroll(GLFWwindow* w, double, double dy) {
  ViewState& s = *stateOf(w);
  mjv_moveCamera(s.model, mjMOUSE_ZOOM, 0, -0.05 * dy, s.scene->scene(), s.scene->camera());
}

void requireDisplay() {
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((!display || !*display) && (!wayland || !*wayland))
    throw Error(
        "no display: `hormodular view` needs a window (DISPLAY is not set). For a video without a display use "
        "`hormodular render ROBOT.xml -o gait.mp4`");
}

GLFWwindow* openWindow(const std::string& robotName) {
  if (!glfwInit()) throw Error("cannot open a window on this display; use `hormodular render` instead");
  GLFWwindow* window = glfwCreateWindow(1200, 900, ("hormodular — " + robotName).c_str(), nullptr, nullptr);
  if (!window) {
    glfwTerminate();
    throw Error("cannot create an OpenGL window; use `hormodular render` instead");
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(1);
  return window;
}

// The camera follows the robot; the keys and the mouse act on s.
std::unique_ptr<RobotScene> trackingScene(GLFWwindow* window, const MujocoModel& model, ViewState& s) {
  s.model = model.model();
  auto scene = std::make_unique<RobotScene>(model, model.model(), SceneOptions{true, true, mjFONTSCALE_150});
  s.scene = scene.get();
  mjvCamera& camera = *scene->camera();
  camera.type = mjCAMERA_TRACKING;
  camera.trackbodyid = model.rootBody();
  camera.distance = 0.9;
  camera.azimuth = 135;
  camera.elevation = -25;
  glfwSetWindowUserPointer(window, &s);
  glfwSetKeyCallback(window, onKey);
  glfwSetMouseButtonCallback(window, onButton);
  glfwSetCursorPosCallback(window, onMove);
  glfwSetScrollCallback(window, onScroll);
  std::cerr << "space: pause   backspace: restart   S: slow motion (1x, 1/4, 1/16)   mouse: rotate (left), move "
               "(right), zoom (scroll)   Q/Esc: quit\n";
  return scene;
}

// Wall-clock seconds since the last call, at most 0.1 s (a stalled window does not jump ahead).
class FrameClock {
 public:
  double advance() {
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - wall_).count();
    wall_ = now;
    return std::min(elapsed, 0.1);
  }

 private:
  std::chrono::steady_clock::time_point wall_ = std::chrono::steady_clock::now();
};

std::string slowdownText(const ViewState& s) {
  return (s.paused ? "  paused" : "") +
         (s.slowdown > 1 ? "  slow x1/" + std::to_string(static_cast<int>(s.slowdown)) : std::string());
}

// A scenario run is recorded beside the window, a few seconds ahead of the frame shown, and played
// back: its events rebuild the wiring and switch welds in the simulation's own model, which the
// live loop does not do.
void playRecording(GLFWwindow* window, ViewState& s, RobotScene& scene, const MujocoModelPtr& model,
                   PreparedRun& prepared) {
  ScenarioRecorder recording(model, *prepared.scenarioTarget, *prepared.scenario, prepared.options,
                             prepared.gaits.get(), [&prepared] { return prepared.moduleColours(); });
  std::unique_ptr<mjData, void (*)(mjData*)> shown(mj_makeData(model->model()), mj_deleteData);
  double playback = 0;  // s into the recording
  FrameClock clock;
  while (!glfwWindowShouldClose(window)) {
    if (s.restart) {
      s.restart = false;
      playback = 0;
    }
    const double elapsed = clock.advance();
    const size_t recorded = recording.waitFor(1);  // the first frame comes at once
    const bool complete = recording.complete();
    const size_t last = recorded - 1;
    if (!s.paused) playback = std::min(playback + elapsed / s.slowdown, static_cast<double>(last) * recording.period());
    const size_t frame = std::min(last, static_cast<size_t>(playback / recording.period()));
    recording.watching(frame);
    const RecordedFrame shownFrame = recording.frame(frame);
    std::copy(shownFrame.qpos.begin(), shownFrame.qpos.end(), shown->qpos);
    mj_forward(model->model(), shown.get());
    int width = 0, height = 0;
    glfwGetFramebufferSize(window, &width, &height);
    scene.update(shown.get(), shownFrame.colours);
    scene.draw(width, height);
    const std::string status = "t = " + std::to_string(static_cast<double>(frame) * recording.period()).substr(0, 6) +
                               (complete ? " s (scenario, recorded)" : " s (scenario, recording)") + slowdownText(s) +
                               "  distance " + std::to_string(shownFrame.distance).substr(0, 5) + " m";
    scene.overlay(status, width, height);
    glfwSwapBuffers(window);
    glfwPollEvents();
  }
}

void runLive(GLFWwindow* window, ViewState& s, RobotScene& scene, const MujocoModelPtr& model, PreparedRun& prepared) {
  auto simulation = std::make_unique<MujocoSimulation>(model);
  auto controller = prepared.makeController();
  auto* hormones = dynamic_cast<HormoneController*>(controller.get());
  auto loop = std::make_unique<ControlLoop>(*simulation, *controller, prepared.options);
  FrameClock clock;
  while (!glfwWindowShouldClose(window)) {
    if (s.restart) {
      s.restart = false;
      loop.reset();
      simulation = std::make_unique<MujocoSimulation>(model);
      controller = prepared.makeController();
      hormones = dynamic_cast<HormoneController*>(controller.get());
      loop = std::make_unique<ControlLoop>(*simulation, *controller, prepared.options);
    }
    const double elapsed = clock.advance();
    if (!s.paused && !loop->done()) {
      const double target = loop->time() + elapsed / s.slowdown;
      while (!loop->done() && loop->time() < target) loop->step();
    }
    int width = 0, height = 0;
    glfwGetFramebufferSize(window, &width, &height);
    scene.update(simulation->data(), hormones ? roleColours(*hormones) : std::vector<Rgba>{});
    scene.draw(width, height);
    const std::string status = "t = " + std::to_string(loop->time()).substr(0, 6) + " s" + slowdownText(s) +
                               "  distance " +
                               std::to_string(simulation->distanceTravelled().value_or(0)).substr(0, 5) + " m";
    scene.overlay(status, width, height);
    glfwSwapBuffers(window);
    glfwPollEvents();
  }
}

void view(const RunCli& args, const MeshCli& meshes) {
  PreparedRun prepared = prepareRun(args);  // bad input is said first, with a display or without
  requireDisplay();
  const RobotDescription& robot = *prepared.loaded.robot;
  const auto model = prepared.scenario
                         ? MujocoModel::build(prepared.loaded.robot, prepared.settings, initialContactCapacity(robot),
                                              meshes.load(prepared.settings), scenarioBolts(*prepared.scenario, robot))
                         : MujocoModel::build(prepared.loaded.robot, prepared.settings, meshes.load(prepared.settings));
  if (prepared.scenario)
    checkRecordingSize(*model, prepared.options.duration,
                       prepared.options.controlPeriodFor(model->settings().timestep));
  GLFWwindow* window = openWindow(prepared.loaded.robot->name());
  ViewState s;
  auto scene = trackingScene(window, *model, s);
  if (prepared.scenario)
    playRecording(window, s, *scene, model, prepared);
  else
    runLive(window, s, *scene, model, prepared);
  scene.reset();  // while its GL context is still current
  glfwDestroyWindow(window);
  glfwTerminate();
}

}  // namespace

void registerViewCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("view", "Watch the simulation live in a window (pause, restart, slow motion, camera)");
  auto args = std::make_shared<RunCli>();
  auto meshes = std::make_shared<MeshCli>();
  args->addTo(sub, 60.0);
  meshes->addTo(sub);
  sub->add_option("--scenario", args->scenario,
                  "Timed events as for simulate: recorded a few seconds ahead of what is shown and played back "
                  "(a detached part falls away, colours change as modules re-discover)")
      ->check(existingFile());
  sub->callback([args, meshes] { view(*args, *meshes); });
}

}  // namespace hormodular::cli
