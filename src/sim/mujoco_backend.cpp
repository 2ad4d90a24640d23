// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/sim/mujoco_backend.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <numbers>

#include "hormodular/files.hpp"
#include "hormodular/gait/oscillator.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/sim/mjcf.hpp"
#include "sim/mujoco_internal.hpp"

namespace hormodular {

namespace {

[[noreturn]] void onMujocoError(const char* message) {
  throw Error(std::string("MuJoCo: ") + message);
}
// Warnings are read per simulation from its mjData (checkWarnings), not from this process-wide hook.
void onMujocoWarning(const char*) {}

constexpr double kDegToRad = std::numbers::pi / 180.0;

struct VfsDeleter {
  void operator()(mjVFS* vfs) const {
    mj_deleteVFS(vfs);
    delete vfs;
  }
};

}  // namespace

namespace {

void addToVfs(mjVFS* vfs, const std::string& name, const std::string& text) {
  if (mj_makeEmptyFileVFS(vfs, name.c_str(), static_cast<int>(text.size())) != 0)
    throw Error("MuJoCo: cannot hold the generated model in memory");
  const int slot = mj_findFileVFS(vfs, name.c_str());
  std::memcpy(vfs->filedata[slot], text.data(), text.size());
}

}  // namespace

mjModel* compileMjcf(const Mjcf& mjcf, const std::string& robotFile) {
  installMujocoHandlers();
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  const std::string name = "hormodular-robot.xml";
  addToVfs(vfs.get(), name, mjcf.main);
  for (const auto& part : mjcf.parts) addToVfs(vfs.get(), part.fileName, part.text);
  for (const auto& asset : mjcf.assets) addToVfs(vfs.get(), asset.fileName, asset.text);
  char error[1024] = "";
  mjModel* model = mj_loadXML(name.c_str(), vfs.get(), error, sizeof error);
  if (!model) throw Error({robotFile, 0}, std::string("MuJoCo rejected the generated model: ") + error);
  // Geoms that collide only through the listed pairs (contype and conaffinity 0, as generateMjcf
  // writes them for every MuJoCo) leave MuJoCo 2.2.2's broad phase nothing to find, but it still
  // runs (8 % of a step): skipped. MJCF's collision="predefined" said the same; MuJoCo 3 refuses it.
  const bool onlyListedPairs =
      model->npair > 0 &&
      std::all_of(model->geom_contype, model->geom_contype + model->ngeom, [](int t) { return t == 0; }) &&
      std::all_of(model->geom_conaffinity, model->geom_conaffinity + model->ngeom, [](int a) { return a == 0; });
  if (onlyListedPairs) model->opt.collision = mjCOL_PAIR;
  return model;
}

mjModel* compileMjcf(const std::string& mjcf, const std::string& robotFile) {
  return compileMjcf(Mjcf{mjcf, {}, {}}, robotFile);
}

void installMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = onMujocoError;
    mju_user_warning = onMujocoWarning;
  });
}

std::shared_ptr<const MujocoModel> MujocoModel::build(RobotPtr robot, const SimulationSettings& settings) {
  const ContactCapacity capacity = initialContactCapacity(*robot);
  return build(std::move(robot), settings, capacity);
}

std::shared_ptr<const MujocoModel> MujocoModel::build(RobotPtr robot, const SimulationSettings& settings,
                                                      std::optional<ModuleMeshes> meshes) {
  const ContactCapacity capacity = initialContactCapacity(*robot);
  return build(std::move(robot), settings, capacity, std::move(meshes));
}

std::shared_ptr<const MujocoModel> MujocoModel::build(RobotPtr robot, const SimulationSettings& settings,
                                                      const ContactCapacity& capacity,
                                                      std::optional<ModuleMeshes> meshes,
                                                      std::vector<SwitchableBolt> bolts) {
  installMujocoHandlers();
  auto built = std::shared_ptr<MujocoModel>(new MujocoModel());
  built->robot_ = std::move(robot);
  built->settings_ = settings;
  built->capacity_ = capacity;
  built->meshes_ = std::move(meshes);
  built->bolts_ = std::move(bolts);
  built->mjcf_ = generateMjcf(*built->robot_, settings, capacity, "hormodular-robot",
                              built->meshes_ ? &*built->meshes_ : nullptr, built->bolts_);
  built->model_ = compileMjcf(built->mjcf_, built->robot_->sourceFile());
  const mjModel* m = built->model_;
  for (const auto& module : built->robot_->modules()) {
    const int joint = mj_name2id(m, mjOBJ_JOINT, jointName(module.index).c_str());
    const int actuator = mj_name2id(m, mjOBJ_ACTUATOR, ("servo" + std::to_string(module.index)).c_str());
    const int body = mj_name2id(m, mjOBJ_BODY, moduleBodyName(module.index).c_str());
    if (joint < 0 || actuator < 0 || body < 0)
      throw Error("generated model lacks module " + std::to_string(module.index));
    built->joints_.push_back({m->jnt_qposadr[joint], m->jnt_dofadr[joint], actuator});
    built->moduleBodies_.push_back(body);
  }
  built->rootBody_ = built->moduleBodies_.at(static_cast<size_t>(kinematicRoot(*built->robot_)));
  for (size_t k = 0; k < built->bolts_.size(); ++k) {
    const int eq = mj_name2id(m, mjOBJ_EQUALITY, boltName(k).c_str());
    if (eq < 0) throw Error("generated model lacks " + boltName(k));
    built->boltEqualities_.push_back(eq);
  }
  for (const auto& module : built->robot_->modules()) {
    int body = built->moduleBodies_[static_cast<size_t>(module.index)];
    while (m->body_parentid[body] != 0) body = m->body_parentid[body];
    built->partJoint_.push_back(m->jnt_qposadr[m->body_jntadr[body]]);
  }
  return built;
}

MujocoModel::~MujocoModel() {
  if (model_) mj_deleteModel(model_);
}

MujocoSimulation::MujocoSimulation(MujocoModelPtr model) : model_(std::move(model)) {
  data_ = mj_makeData(model_->model());
  if (!data_) throw Error("MuJoCo: cannot allocate simulation data");
  reset();
}

MujocoSimulation::~MujocoSimulation() {
  if (data_) mj_deleteData(data_);
  if (own_) mj_deleteModel(own_);
}

const mjModel* MujocoSimulation::current() const {
  return own_ ? own_ : model_->model();
}

void MujocoSimulation::copyModel() {
  if (model_->bolts().empty()) return;
  if (own_) mj_deleteModel(own_);  // a grown model has other sizes
  own_ = mj_copyModel(nullptr, model_->model());
  if (!own_) throw Error("MuJoCo: cannot copy the model");
  for (size_t k = 0; k < bolted_.size(); ++k) own_->eq_active[model_->boltEqualities()[k]] = bolted_[k] ? 1 : 0;
}

void MujocoSimulation::reset() {
  bolted_.clear();
  for (const auto& b : model_->bolts()) bolted_.push_back(b.boltedAtStart);
  limp_.assign(model_->joints().size(), false);
  copyModel();
  mj_resetData(current(), data_);
  mj_forward(current(), data_);
  while (ranOutOfRoom()) {
    growCapacity();
    mj_resetData(current(), data_);
    mj_forward(current(), data_);
  }
  targets_.assign(static_cast<size_t>(jointCount()), 0.0);
  servoTorques_.assign(static_cast<size_t>(jointCount()), 0.0);
  steps_ = 0;
  const auto c = centre();
  start_ = c;
  energy_ = 0;
  yaw_ = 0;
  mass_ = 0;  // every body of a free part (the robot's, also those a scenario unbolts); not the ground's
  const mjModel* m = current();
  for (int body = 1; body < m->nbody; ++body) {
    int part = body;
    while (m->body_parentid[part] != 0) part = m->body_parentid[part];
    if (m->body_dofnum[part] == 6) mass_ += m->body_mass[body];
  }
  // The axis whose heading is followed is the one farther from vertical, so that it stays defined
  // while the root tilts as it walks.
  const mjtNum* r = data_->xmat + 9 * model_->rootBody();  // world from body, row-major: column k is axis k
  headingAxis_ = std::abs(r[6]) <= std::abs(r[7]) ? 0 : 1;
  lastHeading_ = rootHeading();
}

double MujocoSimulation::rootHeading() const {
  const mjtNum* r = data_->xmat + 9 * model_->rootBody();
  return std::atan2(r[3 + headingAxis_], r[headingAxis_]);
}

void MujocoSimulation::measureStep() {
  const auto& joints = model_->joints();
  double power = 0;
  for (size_t i = 0; i < joints.size(); ++i) power += std::abs(servoTorques_[i] * data_->qvel[joints[i].dof]);
  energy_ += power * model_->settings().timestep;
  const double heading = rootHeading();
  yaw_ += std::remainder(heading - lastHeading_, 2 * std::numbers::pi);
  lastHeading_ = heading;
}

std::optional<RobotWork> MujocoSimulation::work() const {
  return RobotWork{energy_, mass_, yaw_};
}

int MujocoSimulation::jointCount() const {
  return static_cast<int>(model_->joints().size());
}

void MujocoSimulation::setJointTargets(std::span<const double> degrees) {
  if (static_cast<int>(degrees.size()) != jointCount())
    throw Error("expected " + std::to_string(jointCount()) + " joint targets, got " + std::to_string(degrees.size()));
  for (size_t i = 0; i < degrees.size(); ++i)
    targets_[i] = std::clamp(degrees[i], -kJointLimitDeg, kJointLimitDeg) * kDegToRad;
}

// The servo: it runs towards the target at up to its top speed and pushes with up to its stall
// torque. commanded speed = clamp(kp·error, ±v_max); torque = clamp(kv·(commanded − actual), ±τ_max).
void MujocoSimulation::applyServos() {
  const SimulationSettings& s = model_->settings();
  const auto& joints = model_->joints();
  const bool implicit = s.servoLoop == ServoLoop::Implicit;
  for (size_t i = 0; i < joints.size(); ++i) {
    const double error = targets_[i] - data_->qpos[joints[i].qpos];
    const double speed = std::clamp(s.positionGain * error, -s.speedLimit, s.speedLimit);
    const double velocity = data_->qvel[joints[i].dof];
    servoTorques_[i] = std::clamp(s.velocityGain * (speed - velocity), -s.torqueLimit, s.torqueLimit);
    // Implicit: the joint's damping (velocity gain) supplies −gain × velocity, the motor the rest.
    data_->ctrl[joints[i].actuator] = implicit ? servoTorques_[i] + s.velocityGain * velocity : servoTorques_[i];
    if (limp_[i]) {
      servoTorques_[i] = 0;
      data_->ctrl[joints[i].actuator] = 0;
    }
  }
}

void MujocoSimulation::step(long steps) {
  const mjModel* m = current();  // changes when the capacity grows
  for (long k = 0; k < steps; ++k) {
    applyServos();
    save(beforeStep_);
    mj_step(m, data_);
    while (ranOutOfRoom()) {
      growCapacity();
      m = current();
      restore(beforeStep_);
      mj_step(m, data_);
    }
    measureStep();
  }
  steps_ += steps;
  checkWarnings();
}

void MujocoSimulation::checkWarnings() {
  static constexpr std::pair<mjtWarning, const char*> kUnstable[] = {
      {mjWARN_BADQACC, "acceleration"}, {mjWARN_BADQVEL, "velocity"}, {mjWARN_BADQPOS, "position"}};
  for (const auto& [warning, quantity] : kUnstable)
    if (data_->warning[warning].number > 0)
      throw Error("the simulation became unstable near t = " + std::to_string(time()) +
                  " s (MuJoCo: NaN, Inf or huge " + quantity + " at degree of freedom " +
                  std::to_string(data_->warning[warning].lastinfo) + "); use a smaller timestep");
}

bool MujocoSimulation::ranOutOfRoom() const {
  return data_->warning[mjWARN_CONTACTFULL].number > 0 || data_->warning[mjWARN_CNSTRFULL].number > 0;
}

void MujocoSimulation::growCapacity() {
  const ContactCapacity now = model_->capacity();
  // Never more than mjData holds (it would fail with "could not create mjData" after its gigabytes).
  const int modules = model_->robot().moduleCount();
  const int mostContacts = (maxConstraintRows(current()->nv) - modules) / 4;
  if (now.contacts >= mostContacts)
    throw Error({model_->robot().sourceFile(), 0},
                "near t = " + formatNumber(time()) + " s the robot makes more than " + std::to_string(mostContacts) +
                    " contacts (with the floor and itself): MuJoCo 2.2.2's simulation data hold no more for " +
                    std::to_string(modules) + " modules");
  model_ = MujocoModel::build(
      model_->robotPtr(), model_->settings(),
      contactCapacityFor(std::min(mostContacts, now.contacts + now.contacts / 2 + 1), model_->robot()),
      model_->meshes(), model_->bolts());
  copyModel();
  mjData* grown = mj_makeData(current());
  if (!grown) throw Error("MuJoCo: cannot allocate simulation data");
  mj_deleteData(data_);
  data_ = grown;
}

void MujocoSimulation::save(SavedState& state) const {
  const mjModel* m = current();
  state.time = data_->time;
  state.qpos.assign(data_->qpos, data_->qpos + m->nq);
  state.qvel.assign(data_->qvel, data_->qvel + m->nv);
  state.act.assign(data_->act, data_->act + m->na);
  state.warmstart.assign(data_->qacc_warmstart, data_->qacc_warmstart + m->nv);
  state.ctrl.assign(data_->ctrl, data_->ctrl + m->nu);
}

void MujocoSimulation::restore(const SavedState& state) {
  data_->time = state.time;
  std::copy(state.qpos.begin(), state.qpos.end(), data_->qpos);
  std::copy(state.qvel.begin(), state.qvel.end(), data_->qvel);
  std::copy(state.act.begin(), state.act.end(), data_->act);
  std::copy(state.warmstart.begin(), state.warmstart.end(), data_->qacc_warmstart);
  std::copy(state.ctrl.begin(), state.ctrl.end(), data_->ctrl);
}

void MujocoSimulation::advance(double seconds) {
  const double dt = model_->settings().timestep;
  const double steps = std::round(seconds / dt);
  if (seconds < 0 || !std::isfinite(steps)) throw Error("cannot advance by " + std::to_string(seconds) + " s");
  if (std::abs(steps * dt - seconds) > 1e-9 * std::max(1.0, seconds))
    throw Error("cannot advance by " + formatNumber(seconds) + " s: not a whole number of " + formatNumber(dt) +
                " s timesteps (make the control period a multiple of the timestep)");
  step(static_cast<long>(steps));
}

double MujocoSimulation::stepPeriod() const {
  return model_->settings().timestep;
}

double MujocoSimulation::time() const {
  return static_cast<double>(steps_) * model_->settings().timestep;
}

std::vector<double> MujocoSimulation::jointAngles() const {
  std::vector<double> angles;
  for (const auto& j : model_->joints()) angles.push_back(data_->qpos[j.qpos] / kDegToRad);
  return angles;
}

void MujocoSimulation::readJointAngles(std::span<double> degrees) const {
  size_t i = 0;
  for (const auto& j : model_->joints()) degrees[i++] = data_->qpos[j.qpos] / kDegToRad;
}

std::vector<double> MujocoSimulation::jointSpeeds() const {
  std::vector<double> speeds;
  for (const auto& j : model_->joints()) speeds.push_back(data_->qvel[j.dof]);
  return speeds;
}

std::vector<double> MujocoSimulation::jointTorques() const {
  return servoTorques_;
}

std::vector<ModulePose> MujocoSimulation::modulePoses() const {
  std::vector<ModulePose> poses;
  for (int body : model_->moduleBodies()) {
    ModulePose pose;
    for (int k = 0; k < 3; ++k) pose.position[static_cast<size_t>(k)] = data_->xpos[3 * body + k];
    for (int k = 0; k < 4; ++k) pose.quaternion[static_cast<size_t>(k)] = data_->xquat[4 * body + k];
    poses.push_back(pose);
  }
  return poses;
}

bool MujocoSimulation::readMotion(std::span<ModuleMotion> motion) const {
  const mjModel* m = current();
  const auto& bodies = model_->moduleBodies();
  const auto& joints = model_->joints();
  for (size_t i = 0; i < bodies.size() && i < motion.size(); ++i) {
    const int body = bodies[i];
    const mjtNum* r = data_->xmat + 9 * body;  // world from body, row-major
    // Gravity (0, 0, -1) in the body frame: minus the third row of the rotation.
    motion[i].gravity = {-r[6], -r[7], -r[8]};
    mjtNum velocity[6];
    mj_objectVelocity(m, data_, mjOBJ_BODY, body, velocity, 1);  // [rotation; translation], body frame
    for (int k = 0; k < 3; ++k) motion[i].angularRateDegS[static_cast<size_t>(k)] = velocity[k] / kDegToRad;
    if (i < joints.size()) motion[i].jointVelocityDegS = data_->qvel[joints[i].dof] / kDegToRad;
  }
  return true;
}

void MujocoSimulation::setBolted(size_t bolt, bool bolted) {
  bolted_.at(bolt) = bolted;
  own_->eq_active[model_->boltEqualities()[bolt]] = bolted ? 1 : 0;
}

void MujocoSimulation::setLimp(int joint, bool limp) {
  limp_.at(static_cast<size_t>(joint)) = limp;
}

std::optional<PlacementOverlap> MujocoSimulation::placeAndBolt(size_t bolt, const std::vector<int>& modules) {
  const mjModel* m = current();
  const auto partRoot = [m](int body) {
    while (m->body_parentid[body] != 0) body = m->body_parentid[body];
    return body;
  };
  const int centrePart = partRoot(model_->rootBody());
  const int eq = model_->boltEqualities()[bolt];
  const int body1 = m->eq_obj1id[eq], body2 = m->eq_obj2id[eq];
  // Where body2 must be: body1's pose times the weld's relative pose.
  mjtNum target[3], targetQuat[4];
  mju_mulPose(target, targetQuat, data_->xpos + 3 * body1, data_->xquat + 4 * body1, m->eq_data + mjNEQDATA * eq + 3,
              m->eq_data + mjNEQDATA * eq + 6);
  // The turn and shift that bring body2 there, applied to every part that holds one of `modules`.
  mjtNum inversePos[3], inverseQuat[4], movePos[3], moveQuat[4];
  mju_negPose(inversePos, inverseQuat, data_->xpos + 3 * body2, data_->xquat + 4 * body2);
  mju_mulPose(movePos, moveQuat, target, targetQuat, inversePos, inverseQuat);
  std::vector<int> moved;  // the moved parts' root bodies
  for (int module : modules) {
    const int root = partRoot(model_->moduleBodies().at(static_cast<size_t>(module)));
    if (root == centrePart)
      throw Error("cannot move module " + std::to_string(module) +
                  ": its part holds the robot's centre (the distance would count the jump)");
    if (std::find(moved.begin(), moved.end(), root) == moved.end()) moved.push_back(root);
  }
  SavedState before;
  save(before);
  for (int root : moved) {
    const int qpos = m->jnt_qposadr[m->body_jntadr[root]];
    mjtNum pos[3], quat[4];
    mju_mulPose(pos, quat, movePos, moveQuat, data_->qpos + qpos, data_->qpos + qpos + 3);
    mju_copy3(data_->qpos + qpos, pos);
    mju_copy4(data_->qpos + qpos + 3, quat);
    mju_normalize4(data_->qpos + qpos + 3);
  }
  // The moved parts start at rest.
  const auto isMoved = [&](int body) { return std::find(moved.begin(), moved.end(), partRoot(body)) != moved.end(); };
  for (int body = 1; body < m->nbody; ++body)
    if (isMoved(body)) mju_zero(data_->qvel + m->body_dofadr[body], m->body_dofnum[body]);
  mj_forward(m, data_);
  // The deepest overlap of a moved box with the ground or a box that did not move: every pair, also
  // those the model never lets collide (boxes bolted together in the robot file), since a part put
  // inside one of those would pass through it.
  std::vector<int> moduleOfBody(static_cast<size_t>(m->nbody), -1);
  for (int module = 0; module < static_cast<int>(model_->moduleBodies().size()); ++module)
    for (const std::string& name : {moduleBodyName(module), moduleHeadName(module)}) {
      const int body = mj_name2id(m, mjOBJ_BODY, name.c_str());
      if (body >= 0) moduleOfBody[static_cast<size_t>(body)] = module;
    }
  const auto isBox = [&](int geom) { return moduleOfBody[static_cast<size_t>(m->geom_bodyid[geom])] >= 0; };
  std::vector<mjContact> contacts(mjMAXCONPAIR);
  std::optional<PlacementOverlap> deepest;
  for (int g1 = 0; g1 < m->ngeom; ++g1) {
    if (!isBox(g1) || !isMoved(m->geom_bodyid[g1])) continue;
    for (int g2 = 0; g2 < m->ngeom; ++g2) {
      const int b2 = m->geom_bodyid[g2];
      const bool floor = b2 == 0;  // the ground: a plane, a height field or the steps of a terrain
      if (!floor && (!isBox(g2) || isMoved(b2))) continue;
      const bool inOrder = m->geom_type[g1] <= m->geom_type[g2];
      const int a = inOrder ? g1 : g2, b = inOrder ? g2 : g1;
      const mjfCollision collide = mjCOLLISIONFUNC[m->geom_type[a]][m->geom_type[b]];
      if (!collide) continue;
      const int found = collide(m, data_, contacts.data(), a, b, 0);
      for (int k = 0; k < found; ++k) {
        const double depth = -contacts[static_cast<size_t>(k)].dist;
        if (depth <= kPlacementOverlapLimit || (deepest && depth <= deepest->depth)) continue;
        deepest = PlacementOverlap{moduleOfBody[static_cast<size_t>(m->geom_bodyid[g1])],
                                   floor ? std::nullopt : std::optional(moduleOfBody[static_cast<size_t>(b2)]), depth};
      }
    }
  }
  if (deepest) {
    restore(before);
    mj_forward(m, data_);
    return deepest;
  }
  setBolted(bolt, true);
  mj_forward(m, data_);
  return std::nullopt;
}

std::array<double, 3> MujocoSimulation::centre() const {
  const int root = model_->rootBody();
  return {data_->subtree_com[3 * root], data_->subtree_com[3 * root + 1], data_->subtree_com[3 * root + 2]};
}

std::optional<double> MujocoSimulation::heightGained() const {
  return centre()[2] - start_[2];
}

std::optional<double> MujocoSimulation::distanceTravelled() const {
  const auto c = centre();
  return std::hypot(c[0] - start_[0], c[1] - start_[1]);
}

}  // namespace hormodular
