// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "hormodular/robot/backend.hpp"
#include "hormodular/sim/mjcf.hpp"
#include "hormodular/sim/settings.hpp"
#include "hormodular/topology/robot_description.hpp"

struct mjModel_;
struct mjData_;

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

// Where a placed part would sit inside something: `module` (of the part) in the floor
// (`otherModule` empty) or in module `otherModule`, `depth` metres deep.
struct PlacementOverlap {
  int module = 0;
  std::optional<int> otherModule;
  double depth = 0;
};
// How deep a placed part may sit in the floor or another module. A robot at rest sinks about a
// hundredth of this into the floor (soft contacts; a walking one up to a few millimetres for a
// moment at impacts); MuJoCo pushes an overlap out by its depth, so the robot's centre moves by
// at most about this much. The part bolted on a walking robot whose joints are bent can be
// centimetres deep: that is refused.
inline constexpr double kPlacementOverlapLimit = 0.002;  // m

// The MuJoCo backend: one running simulation of a model. Deterministic: the same targets give the
// same bits. When a step finds more contacts than the model's buffers hold, the simulation switches
// to a model with 1.5 times the capacity and redoes the step from the saved state, so the result is
// the one a large enough buffer gives from the start.
class MujocoSimulation final : public RobotBackend {
 public:
  explicit MujocoSimulation(MujocoModelPtr model);
  ~MujocoSimulation() override;
  MujocoSimulation(const MujocoSimulation&) = delete;
  MujocoSimulation& operator=(const MujocoSimulation&) = delete;

  void reset();

  int jointCount() const override;
  void setJointTargets(std::span<const double> degrees) override;
  void advance(double seconds) override;
  std::optional<double> heightGained() const override;
  double time() const override;
  std::vector<double> jointAngles() const override;
  void readJointAngles(std::span<double> degrees) const override;
  std::vector<ModulePose> modulePoses() const override;
  bool readMotion(std::span<ModuleMotion> motion) const override;
  std::optional<double> distanceTravelled() const override;

  // Advances exactly `steps` physics steps.
  void step(long steps);
  long stepCount() const { return steps_; }
  std::array<double, 3> centre() const;      // centre of mass of the whole robot
  std::vector<double> jointSpeeds() const;   // rad/s
  std::vector<double> jointTorques() const;  // N·m, what each servo applied in the last step
  const mjData_* data() const { return data_; }

  // Scenario runs (a model with bolts): unbolts or bolts bolt k from the next step on.
  void setBolted(size_t bolt, bool bolted);
  // Moves the parts holding `modules` as one rigid piece so that bolt k's halves meet in the mated
  // pose (at rest), then bolts it: the part is put where the event bolts it. A placement never
  // moves the part that holds the robot's centre (Error: the centre would jump). When the placed
  // part would sit inside the floor or inside a module outside it deeper than
  // kPlacementOverlapLimit, nothing moves, the bolt stays open and the deepest overlap is returned
  // (MuJoCo would push the part out and fling the robot with it).
  std::optional<PlacementOverlap> placeAndBolt(size_t bolt, const std::vector<int>& modules);
  // A limp joint's servo applies no torque (the joint keeps only its damping).
  void setLimp(int joint, bool limp);
  const MujocoModel& model() const { return *model_; }  // the current one (its capacity may have grown)

 private:
  void applyServos();
  void checkWarnings();
  bool ranOutOfRoom() const;
  void growCapacity();  // a model with 1.5 times the contacts; the state carries over

  struct SavedState {
    double time = 0;
    std::vector<double> qpos, qvel, act, warmstart, ctrl;
  };
  void save(SavedState& state) const;
  void restore(const SavedState& state);

  const mjModel_* current() const;  // the model stepped: the own copy when bolts switch
  void copyModel();                 // the own copy, with the bolts' current state

  MujocoModelPtr model_;
  mjModel_* own_ = nullptr;
  std::vector<bool> bolted_;
  std::vector<bool> limp_;
  mjData_* data_ = nullptr;
  std::vector<double> targets_;       // rad
  std::vector<double> servoTorques_;  // N·m
  SavedState beforeStep_;
  std::array<double, 3> start_{};
  long steps_ = 0;
};

}  // namespace hormodular
