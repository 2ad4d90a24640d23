// SPDX-License-Identifier: GPL-3.0-or-later
// The compiled model (MujocoModel); the running simulation is mujoco_simulation.hpp.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "hormodular/sim/mjcf.hpp"
#include "hormodular/sim/settings.hpp"
#include "hormodular/topology/robot_description.hpp"

struct mjModel_;

namespace hormodular {

// The compiled MuJoCo model of one robot with one set of settings. Immutable once built and safe to
// share between threads; each simulation makes its own mjData.
class MujocoModel {
 public:
  static std::shared_ptr<const MujocoModel> build(RobotPtr robot, const SimulationSettings& settings);
  static std::shared_ptr<const MujocoModel> build(RobotPtr robot, const SimulationSettings& settings,
                                                  const ContactCapacity& capacity,
                                                  std::optional<ModuleMeshes> meshes = std::nullopt,
                                                  std::vector<SwitchableBolt> bolts = {});  // bolts: see SwitchableBolt
  // With the module's printed parts drawn instead of its boxes (render, view); the same physics.
  static std::shared_ptr<const MujocoModel> build(RobotPtr robot, const SimulationSettings& settings,
                                                  std::optional<ModuleMeshes> meshes);
  ~MujocoModel();
  MujocoModel(const MujocoModel&) = delete;
  MujocoModel& operator=(const MujocoModel&) = delete;

  const mjModel_* model() const { return model_; }
  const RobotDescription& robot() const { return *robot_; }
  const SimulationSettings& settings() const { return settings_; }
  const Mjcf& mjcf() const { return mjcf_; }
  const ContactCapacity& capacity() const { return capacity_; }
  const std::optional<ModuleMeshes>& meshes() const { return meshes_; }
  RobotPtr robotPtr() const { return robot_; }

  struct JointAddress {
    int qpos = 0;
    int dof = 0;
    int actuator = 0;
  };
  const std::vector<JointAddress>& joints() const { return joints_; }
  const std::vector<int>& moduleBodies() const { return moduleBodies_; }
  int rootBody() const { return rootBody_; }  // the root of the kinematic tree: its subtree is the whole robot

  const std::vector<SwitchableBolt>& bolts() const { return bolts_; }
  const std::vector<int>& boltEqualities() const { return boltEqualities_; }
  // Per module, the free joint of the part its body hangs from (its qpos address; one per part).
  const std::vector<int>& partJoint() const { return partJoint_; }

 private:
  MujocoModel() = default;
  RobotPtr robot_;
  SimulationSettings settings_;
  ContactCapacity capacity_;
  std::optional<ModuleMeshes> meshes_;
  Mjcf mjcf_;
  mjModel_* model_ = nullptr;
  std::vector<JointAddress> joints_;
  std::vector<int> moduleBodies_;
  int rootBody_ = 0;
  std::vector<SwitchableBolt> bolts_;
  std::vector<int> boltEqualities_;
  std::vector<int> partJoint_;
};

using MujocoModelPtr = std::shared_ptr<const MujocoModel>;

}  // namespace hormodular
