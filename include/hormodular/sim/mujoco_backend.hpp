// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <memory>
#include <vector>

#include "hormodular/robot/backend.hpp"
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
  ~MujocoModel();
  MujocoModel(const MujocoModel&) = delete;
  MujocoModel& operator=(const MujocoModel&) = delete;

  const mjModel_* model() const { return model_; }
  const RobotDescription& robot() const { return *robot_; }
  const SimulationSettings& settings() const { return settings_; }
  const std::string& mjcf() const { return mjcf_; }

  struct JointAddress {
    int qpos = 0;
    int dof = 0;
    int actuator = 0;
  };
  const std::vector<JointAddress>& joints() const { return joints_; }
  const std::vector<int>& moduleBodies() const { return moduleBodies_; }
  int rootBody() const { return rootBody_; }

 private:
  MujocoModel() = default;
  RobotPtr robot_;
  SimulationSettings settings_;
  std::string mjcf_;
  mjModel_* model_ = nullptr;
  std::vector<JointAddress> joints_;
  std::vector<int> moduleBodies_;
  int rootBody_ = 0;
};

using MujocoModelPtr = std::shared_ptr<const MujocoModel>;

// The MuJoCo backend: one running simulation of a model. Deterministic: the same targets give the
// same bits.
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
  double time() const override;
  std::vector<double> jointAngles() const override;
  void readJointAngles(std::span<double> degrees) const override;
  std::vector<ModulePose> modulePoses() const override;
  std::optional<double> distanceTravelled() const override;

  // Advances exactly `steps` physics steps.
  void step(long steps);
  long stepCount() const { return steps_; }
  std::array<double, 3> centre() const;  // centre of mass of the whole robot
  std::vector<double> jointSpeeds() const;  // rad/s
  std::vector<double> jointTorques() const;  // N·m
  const mjData_* data() const { return data_; }
  const MujocoModel& model() const { return *model_; }

 private:
  void applyServos();
  void checkWarnings();

  MujocoModelPtr model_;
  mjData_* data_ = nullptr;
  std::vector<double> targets_;  // rad
  std::array<double, 3> start_{};
  long steps_ = 0;
};

// Compiles MJCF text with MuJoCo; throws Error (never exits, never writes MUJOCO_LOG.TXT) when
// MuJoCo rejects it. The caller owns the result (mj_deleteModel).
mjModel_* compileMjcf(const std::string& mjcf, const std::string& origin);

// Installs MuJoCo error/warning handlers that turn them into hormodular::Error (once per process).
void installMujocoHandlers();

}  // namespace hormodular
