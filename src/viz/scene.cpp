// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/viz/scene.hpp"

#include <mujoco/mujoco.h>

#include "hormodular/sim/mjcf.hpp"

namespace hormodular {

Rgba roleColour(const std::string& role) {
  if (role == "head") return {0.85f, 0.15f, 0.15f, 1};
  if (role == "shoulder") return {0.55f, 0.25f, 0.75f, 1};
  if (role == "limb") return {0.15f, 0.45f, 0.85f, 1};
  if (role == "leg") return {0.2f, 0.7f, 0.3f, 1};
  return {0.55f, 0.55f, 0.55f, 1};
}

ModuleColouring::ModuleColouring(const MujocoModel& model) {
  const mjModel* m = model.model();
  owners_.assign(static_cast<size_t>(m->ngeom), GeomOwner{});
  for (int i = 0; i < model.robot().moduleCount(); ++i)
    for (const auto& [half, bodyHalf] : {std::pair{moduleBodyName(i), true}, std::pair{moduleHeadName(i), false}})
      for (const std::string& geom : {half, meshGeomName(half)}) {
        const int id = mj_name2id(m, mjOBJ_GEOM, geom.c_str());
        if (id >= 0) owners_[static_cast<size_t>(id)] = {i, bodyHalf};
      }
}

void ModuleColouring::apply(mjvScene* scene, const std::vector<Rgba>& colours) const {
  if (colours.empty()) return;
  for (int g = 0; g < scene->ngeom; ++g) {
    mjvGeom& geom = scene->geoms[g];
    if (geom.objtype != mjOBJ_GEOM || geom.objid < 0 || geom.objid >= static_cast<int>(owners_.size())) continue;
    const GeomOwner& owner = owners_[static_cast<size_t>(geom.objid)];
    if (owner.module < 0 || owner.module >= static_cast<int>(colours.size())) continue;
    const Rgba& c = colours[static_cast<size_t>(owner.module)];
    const float shade = owner.bodyHalf ? 0.7f : 1.0f;
    for (int k = 0; k < 3; ++k) geom.rgba[k] = c[static_cast<size_t>(k)] * shade;
    geom.rgba[3] = c[3];
  }
}

struct RobotScene::Impl {
  mjvScene scene{};
  mjvCamera camera{};
  mjvOption option{};
  mjrContext gl{};
  ModuleColouring colouring;
  explicit Impl(const MujocoModel& model) : colouring(model) {}
  ~Impl() {
    mjr_freeContext(&gl);
    mjv_freeScene(&scene);
  }
};

RobotScene::RobotScene(const MujocoModel& model, const mjModel* drawn, SceneOptions options)
    : impl_(std::make_unique<Impl>(model)), drawn_(drawn) {
  mjv_defaultCamera(&impl_->camera);
  mjv_defaultOption(&impl_->option);
  mjv_defaultScene(&impl_->scene);
  mjr_defaultContext(&impl_->gl);
  mjv_makeScene(drawn, &impl_->scene, 2000);
  mjr_makeContext(drawn, &impl_->gl, options.fontScale);
  impl_->scene.flags[mjRND_SHADOW] = options.shadows ? 1 : 0;
  impl_->scene.flags[mjRND_REFLECTION] = options.reflections ? 1 : 0;
}

RobotScene::~RobotScene() = default;

void RobotScene::update(const mjData* data, const std::vector<Rgba>& moduleColours) {
  mjv_updateScene(drawn_, const_cast<mjData*>(data), &impl_->option, nullptr, &impl_->camera, mjCAT_ALL, &impl_->scene);
  impl_->colouring.apply(&impl_->scene, moduleColours);
}

void RobotScene::draw(int width, int height) {
  mjr_render(mjrRect{0, 0, width, height}, &impl_->scene, &impl_->gl);
}

void RobotScene::overlay(const std::string& text, int width, int height) {
  mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, mjrRect{0, 0, width, height}, text.c_str(), nullptr, &impl_->gl);
}

mjvCamera* RobotScene::camera() {
  return &impl_->camera;
}
mjvScene* RobotScene::scene() {
  return &impl_->scene;
}
mjrContext* RobotScene::gl() {
  return &impl_->gl;
}

}  // namespace hormodular
