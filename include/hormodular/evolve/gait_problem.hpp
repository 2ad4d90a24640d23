// SPDX-License-Identifier: GPL-3.0-or-later
// The pagmo problem: "simulate this gait open-loop, return minus its speed" (SPEC §7).
#pragma once

#include <boost/serialization/version.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/s11n.hpp>
#include <pagmo/types.hpp>
#include <string>

#include "hormodular/gait/genotype.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "hormodular/sim/simulation_pool.hpp"

namespace hormodular {

// Bounds of each gene. Defaults from the thesis (SPEC §7).
struct GenotypeBounds {
  double amplitudeMin = 0, amplitudeMax = 60;
  double offsetMin = -15, offsetMax = 15;
  double phaseMin = 0, phaseMax = 360;
  double frequencyMin = 0, frequencyMax = 1.5;

  // "A=0:80,O=-45:45,PHI=0:360,F=0:1.5" (any subset, in any order); throws Error when malformed.
  static GenotypeBounds parse(const std::string& text) { return parse(text, GenotypeBounds{}); }
  static GenotypeBounds parse(const std::string& text, GenotypeBounds base);
  std::string toString() const;
  void validate() const;
  bool operator==(const GenotypeBounds&) const = default;

  template <class Archive>
  void serialize(Archive& ar, unsigned) {
    ar& amplitudeMin& amplitudeMax& offsetMin& offsetMax& phaseMin& phaseMax& frequencyMin& frequencyMax;
  }
};

// Decision vector layout: A0 O0 Φ0 A1 O1 Φ1 … f, one A O Φ per parameter set.
std::size_t genotypeDimension(int parameterSets);
// Candidates with |O| + A > 90 are repaired, never rejected: the amplitude is cut to 90 − |O|.
Genotype decodeGenotype(const pagmo::vector_double& x);
pagmo::vector_double encodeGenotype(const Genotype& genotype);
// The seed's normalised vectors: every gene in [-1, 1] maps linearly onto its bounds.
Genotype denormalizeGenotype(const Genotype& normalized, const GenotypeBounds& bounds, const std::string& where = "");

class GaitProblem {
 public:
  GaitProblem() = default;  // pagmo needs it; an unconfigured problem throws when used
  // One parameter set per key `protocol` gives the robot's modules (throws Error when it gives
  // none), so the best individual is exactly what the hormone controller will run.
  GaitProblem(std::string robotXml, std::string robotFile, SimulationSettings settings, GenotypeBounds bounds,
              double evaluationTime, Protocol protocol);

  pagmo::vector_double fitness(const pagmo::vector_double& x) const;
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const;
  std::string get_name() const { return "hormodular gait speed"; }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::constant; }

  // Speed in m/s of the open-loop gait x over the evaluation time.
  double speed(const pagmo::vector_double& x) const;
  // The parameters of x by module index (each module runs its key's set).
  Genotype moduleGenotype(const pagmo::vector_double& x) const;
  Protocol protocol() const { return protocol_; }
  int parameterSets() const { return parameterSets_; }
  const RobotPtr& robot() const { return robot_; }
  const std::string& robotXml() const { return robotXml_; }
  const SimulationSettings& settings() const { return settings_; }
  const GenotypeBounds& bounds() const { return bounds_; }
  double evaluationTime() const { return evaluationTime_; }

  template <class Archive>
  void save(Archive& ar, unsigned) const {
    ar << robotXml_ << robotFile_ << evaluationTime_ << bounds_;
    saveSettings(ar);
    ar << static_cast<int>(settings_.contactPairs) << static_cast<int>(settings_.servoLoop);
    ar << static_cast<int>(protocol_);
    ar << settings_.module.name;
  }
  // Version 0 (round 1 checkpoints) had no protocol: one set per module, the thesis protocol.
  template <class Archive>
  void load(Archive& ar, unsigned version) {
    ar >> robotXml_ >> robotFile_ >> evaluationTime_ >> bounds_;
    loadSettings(ar);
    // Checkpoints of version 0 predate these settings: round 1 had the broad phase and the explicit
    // loop.
    int pairs = static_cast<int>(ContactPairs::Broadphase), loop = static_cast<int>(ServoLoop::Explicit);
    if (version >= 1) ar >> pairs >> loop;
    settings_.contactPairs =
        pairs == static_cast<int>(ContactPairs::Auto) ? ContactPairs::Auto : ContactPairs::Broadphase;
    settings_.servoLoop = loop == static_cast<int>(ServoLoop::Implicit) ? ServoLoop::Implicit : ServoLoop::Explicit;
    // Before version 2 there was one parameter set per module and the thesis protocol.
    int protocol = static_cast<int>(Protocol::Thesis);
    if (version >= 2) ar >> protocol;
    protocol_ = static_cast<Protocol>(protocol);
    // Before version 3 every robot was built of the default module.
    std::string module = settings_.module.name;
    if (version >= 3) ar >> module;
    settings_.module = cad::simulatedModule(module);
    build();
  }
  BOOST_SERIALIZATION_SPLIT_MEMBER()

 private:
  template <class Archive>
  void saveSettings(Archive& ar) const {
    ar << settings_.timestep << settings_.friction << settings_.torqueLimit << settings_.speedLimit
       << settings_.positionGain << settings_.velocityGain << settings_.armature << settings_.contactTimeConstant
       << settings_.contactDampingRatio << settings_.solverIterations;
  }
  template <class Archive>
  void loadSettings(Archive& ar) {
    ar >> settings_.timestep >> settings_.friction >> settings_.torqueLimit >> settings_.speedLimit >>
        settings_.positionGain >> settings_.velocityGain >> settings_.armature >> settings_.contactTimeConstant >>
        settings_.contactDampingRatio >> settings_.solverIterations;
  }
  void build();

  std::string robotXml_;
  std::string robotFile_;
  SimulationSettings settings_;
  GenotypeBounds bounds_;
  double evaluationTime_ = 30;
  Protocol protocol_ = Protocol::Thesis;
  std::vector<int> setOfModule_;  // by module index
  int parameterSets_ = 0;
  RobotPtr robot_;
  MujocoModelPtr model_;                  // immutable, shared by copies and threads
  std::shared_ptr<SimulationPool> pool_;  // this problem's simulations, shared by its copies
};

// Speed in m/s of an open-loop genotype (by module index) from the simulation's current state (a
// fresh or reset simulation: the start pose) over `evaluationTime`.
double openLoopSpeed(MujocoSimulation& simulation, const Genotype& genotype, double evaluationTime);

}  // namespace hormodular

BOOST_CLASS_VERSION(hormodular::GaitProblem, 3)

PAGMO_S11N_PROBLEM_EXPORT_KEY(hormodular::GaitProblem)
