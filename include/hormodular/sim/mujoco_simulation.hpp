// SPDX-License-Identifier: GPL-3.0-or-later
// The MuJoCo backend: a running simulation (MujocoSimulation) of a compiled model (mujoco_model.hpp).
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "hormodular/robot/backend.hpp"
#include "hormodular/sim/mujoco_model.hpp"

struct mjData_;

namespace hormodular {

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
  double stepPeriod() const override;  // the model's timestep
  std::vector<double> jointAngles() const override;
  void readJointAngles(std::span<double> degrees) const override;
  std::vector<ModulePose> modulePoses() const override;
  bool readMotion(std::span<ModuleMotion> motion) const override;
  std::optional<double> distanceTravelled() const override;

  // Advances exactly `steps` physics steps.
  void step(long steps);
  long stepCount() const { return steps_; }
  std::array<double, 3> centre() const;  // centre of mass of the whole robot
  std::optional<std::array<std::array<double, 3>, 2>> centreStartAndNow() const override {
    return std::array<std::array<double, 3>, 2>{start_, centre()};
  }
  std::optional<RobotWork> work() const override;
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
  void measureStep();          // adds one physics step's servo work and turn
  double rootHeading() const;  // rad: where the root module's tracked axis points, seen from above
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
  double energy_ = 0;       // J since the start
  double mass_ = 0;         // kg
  double yaw_ = 0;          // rad since the start, unwrapped
  double lastHeading_ = 0;  // rad, rootHeading() after the last step
  int headingAxis_ = 0;     // the root body's axis (x or y) that lay flattest at the start
};

}  // namespace hormodular
