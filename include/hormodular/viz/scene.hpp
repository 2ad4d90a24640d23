// SPDX-License-Identifier: GPL-3.0-or-later
// The robot as drawn, for offscreen renders and the live viewer alike: MuJoCo's scene and GPU
// context of a model, module colours, a camera. Meshes, when the model has them, are the model's
// (MujocoModel::build with ModuleMeshes): nothing here depends on them but the colours.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "hormodular/sim/mujoco_backend.hpp"

struct mjModel_;
struct mjData_;
struct mjvScene_;
struct mjvCamera_;
struct mjrContext_;

namespace hormodular {

using Rgba = std::array<float, 4>;

// Colours for renders and the viewer: by role with the hormone controller (grey before discovery).
Rgba roleColour(const std::string& role);

// Recolours the modules of a MuJoCo scene (after mjv_updateScene), by module index; the body half a
// shade darker than the head half so the hinge stays visible. Boxes and meshes alike.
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

struct SceneOptions {
  bool shadows = false;  // ~3x slower in software GL
  bool reflections = false;
  int fontScale = 100;  // MuJoCo's mjtFontScale: 100, 150, 200…
};

// Needs an OpenGL context current on this thread while it lives (made, used and freed there).
class RobotScene {
 public:
  // `drawn` is the mjModel drawn: `model`'s own, or a copy of it (renders set their frame size on a
  // copy); it must outlive the scene.
  RobotScene(const MujocoModel& model, const mjModel_* drawn, SceneOptions options);
  ~RobotScene();
  RobotScene(const RobotScene&) = delete;
  RobotScene& operator=(const RobotScene&) = delete;

  // The scene of this state of the simulation, modules recoloured (`moduleColours` may be empty).
  void update(const mjData_* data, const std::vector<Rgba>& moduleColours = {});
  void draw(int width, int height);                              // into the current buffer, viewport from (0, 0)
  void overlay(const std::string& text, int width, int height);  // top left

  mjvCamera_* camera();
  mjvScene_* scene();
  mjrContext_* gl();
  const mjModel_* drawn() const { return drawn_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const mjModel_* drawn_;
};

}  // namespace hormodular
