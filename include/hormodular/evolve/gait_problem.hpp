// SPDX-License-Identifier: GPL-3.0-or-later
// The pagmo problem: "simulate this gait open-loop, return minus its speed" (docs/spec.md §7).
#pragma once

#include <algorithm>
#include <array>
#include <boost/serialization/string.hpp>
#include <boost/serialization/vector.hpp>
#include <boost/serialization/version.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/s11n.hpp>
#include <pagmo/types.hpp>
#include <string>

#include "hormodular/gait/genotype.hpp"
#include "hormodular/gait/genotype_bounds.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/keyed_gait.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "hormodular/sim/simulation_pool.hpp"

namespace hormodular {

// How candidates are evaluated beyond the physics: the gait model and the hormone transport.
// With the sinusoid and the ideal transport a candidate runs open loop (the thesis' evaluation);
// otherwise every module runs the hormone controller with the candidate keyed into its table, on
// this transport, so a gait is evolved for the clocks it will run on. An evolution run sets the
// transport's seed to its own: every candidate meets the same clocks and losses.
struct EvaluationSetup {
  std::string gaitModel = kDefaultGaitModelName;
  TransportSettings transport;
  // The grounds every candidate walks on (evolve --terrain, several times); its fitness is the
  // mean of its speeds, or the least with aggregateMin. Empty: the settings' own ground.
  std::vector<Terrain> terrains;
  bool aggregateMin = false;
  Fitness fitness;  // what a run is worth (--fitness; speed by default)
  // evolve --objectives: two or more measures, each scored from the same run (empty: one, `fitness`).
  std::vector<Fitness> objectives;
  // The measures a candidate is scored on: the objectives, or the fitness alone.
  std::vector<Fitness> scored() const { return objectives.empty() ? std::vector<Fitness>{fitness} : objectives; }
  bool closedLoop() const { return gaitModel != kDefaultGaitModelName || transport.concurrent(); }
  bool operator==(const EvaluationSetup& o) const {
    const auto& a = transport;
    const auto& b = o.transport;
    return gaitModel == o.gaitModel && terrains == o.terrains && aggregateMin == o.aggregateMin &&
           fitness == o.fitness && objectives == o.objectives && a.loss == b.loss && a.duplicate == b.duplicate &&
           a.latencyMs == b.latencyMs && a.driftPpm == b.driftPpm && a.randomPhase == b.randomPhase &&
           a.commPeriod == b.commPeriod;
  }
  template <class Archive>
  void serialize(Archive& ar, unsigned) {
    ar& gaitModel& transport.loss& transport.duplicate& transport.latencyMs& transport.driftPpm& transport
        .randomPhase& transport.seed& transport.commPeriod;
  }
};

// Decision vector layout: A0 O0 Φ0 A1 O1 Φ1 … f, one A O Φ per parameter set (then the gait
// model's columns after each Φ: A0 O0 Φ0 K0 …).
std::size_t genotypeDimension(int parameterSets, std::size_t extraColumns = 0);
// Candidates with |O| + A > 90 are repaired, never rejected: the amplitude is cut to 90 − |O|.
Genotype decodeGenotype(const pagmo::vector_double& x, std::size_t extraColumns = 0);
pagmo::vector_double encodeGenotype(const Genotype& genotype);

// The registered protocol of this name; throws Error for one this program does not know.
Protocol protocolForCheckpoint(const std::string& name);

class GaitProblem {
 public:
  GaitProblem() = default;  // pagmo needs it; an unconfigured problem throws when used
  // One parameter set per key `protocol` gives the robot's modules (throws Error when it gives
  // none), so the best individual is exactly what the hormone controller will run.
  GaitProblem(std::string robotXml, std::string robotFile, SimulationSettings settings, GenotypeBounds bounds,
              double evaluationTime, Protocol protocol, EvaluationSetup evaluation = {});

  // pagmo's objectives, each to be minimised: minus a higher-is-better score, a lower-is-better one as it is.
  pagmo::vector_double fitness(const pagmo::vector_double& x) const;
  pagmo::vector_double::size_type get_nobj() const { return std::max<std::size_t>(1, evaluation_.objectives.size()); }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const;
  std::string get_name() const { return "hormodular gait speed"; }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::constant; }

  // The score of x under the evaluation's fitness (m/s for `speed`, the default), aggregated over
  // its grounds; pagmo's objective is its negative (its value for a lower-is-better fitness).
  double speed(const pagmo::vector_double& x) const;
  // The parameters of x by module index (each module runs its key's set).
  Genotype moduleGenotype(const pagmo::vector_double& x) const;
  // The gait x is, keyed as the hormone controller runs it (one table, for the protocol's
  // configuration of the robot): what a gait folder holds.
  KeyedGait keyedGait(const pagmo::vector_double& x) const;
  // The key of each parameter set, in the decision vector's order.
  const std::vector<GaitTable::Key>& keys() const { return setKeys_; }
  Protocol protocol() const { return protocol_; }
  int parameterSets() const { return parameterSets_; }
  const RobotPtr& robot() const { return robot_; }
  const std::string& robotXml() const { return robotXml_; }
  const SimulationSettings& settings() const { return settings_; }
  const GenotypeBounds& bounds() const { return bounds_; }
  double evaluationTime() const { return evaluationTime_; }
  const EvaluationSetup& evaluation() const { return evaluation_; }
  const GaitModelPtr& gaitModel() const { return gaitModel_; }

  template <class Archive>
  void save(Archive& ar, unsigned) const {
    ar << robotXml_ << robotFile_ << evaluationTime_ << bounds_;
    saveSettings(ar);
    ar << static_cast<int>(settings_.contactPairs) << static_cast<int>(settings_.servoLoop);
    ar << protocol_.name();
    ar << settings_.module.name;
    ar << evaluation_;
    const auto count = static_cast<std::uint32_t>(evaluation_.terrains.size());
    ar << count << evaluation_.aggregateMin;
    for (const Terrain& t : evaluation_.terrains) {
      const bool hasFriction = t.friction.has_value();
      const double friction = t.friction.value_or(0);
      ar << t.kind << t.numbers << t.file << t.rows << t.columns << t.heights << hasFriction << friction;
    }
    ar << evaluation_.fitness.kind << evaluation_.fitness.numbers;
    const auto objectives = static_cast<std::uint32_t>(evaluation_.objectives.size());
    ar << objectives;
    for (const Fitness& f : evaluation_.objectives) ar << f.kind << f.numbers;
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
    // Versions 2 and 3 numbered the two built-in protocols; from version 4 it is by name.
    protocol_ = Protocol::thesis();
    if (version >= 4) {
      std::string name;
      ar >> name;
      protocol_ = protocolForCheckpoint(name);
    } else if (version >= 2) {
      int protocol = 0;
      ar >> protocol;
      protocol_ = protocol == 1 ? Protocol::tree() : Protocol::thesis();
    }
    // Before version 3 every robot was built of the default module.
    std::string module = settings_.module.name;
    if (version >= 3) ar >> module;
    settings_.module = cad::simulatedModule(module);
    // Before version 4 every run evolved the sinusoid, open loop.
    evaluation_ = {};
    if (version >= 4) ar >> evaluation_;
    // Before version 5 every run evolved on the flat floor.
    if (version >= 5) {
      std::uint32_t count = 0;
      ar >> count >> evaluation_.aggregateMin;
      evaluation_.terrains.resize(count);
      for (Terrain& t : evaluation_.terrains) loadTerrain(ar, version, t);
    }
    // Before version 6 every run's fitness was its speed.
    if (version >= 6) {
      ar >> evaluation_.fitness.kind >> evaluation_.fitness.numbers;
      evaluation_.fitness.definition();  // a plugin's measure, not loaded: an error naming it
    }
    // Before version 7 every run had one objective.
    if (version >= 7) {
      std::uint32_t objectives = 0;
      ar >> objectives;
      evaluation_.objectives.resize(objectives);
      for (Fitness& f : evaluation_.objectives) {
        ar >> f.kind >> f.numbers;
        f.definition();
      }
    }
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
  // From version 6 a terrain is its kind's name and numbers; version 5 had the five kinds' fields.
  template <class Archive>
  static void loadTerrain(Archive& ar, unsigned version, Terrain& t) {
    bool hasFriction = false;
    double friction = 0;
    if (version >= 6) {
      ar >> t.kind >> t.numbers >> t.file >> t.rows >> t.columns >> t.heights >> hasFriction >> friction;
    } else {
      int kind = 0;
      std::uint64_t seed = 1;
      double slope, azimuth, amplitude, wavelength, stepHeight, stepDepth, sizeX, sizeY, maxHeight;
      ar >> kind >> slope >> azimuth >> amplitude >> wavelength >> seed >> stepHeight >> stepDepth >> t.file >> sizeX >>
          sizeY >> maxHeight >> t.rows >> t.columns >> t.heights >> hasFriction >> friction;
      const std::array<std::pair<const char*, std::vector<double>>, 5> kinds{
          {{"flat", {}},
           {"slope", {slope, azimuth}},
           {"rough", {amplitude, wavelength, static_cast<double>(seed)}},
           {"steps", {stepHeight, stepDepth}},
           {"heightmap", {sizeX, sizeY, maxHeight}}}};
      const auto& [name, numbers] = kinds.at(static_cast<size_t>(std::clamp(kind, 0, 4)));
      t.kind = name;
      t.numbers = numbers;
    }
    if (hasFriction) t.friction = friction;
    t.definition();  // a kind this program does not have (a plugin's, not loaded): an error naming it
  }
  void build();

  std::string robotXml_;
  std::string robotFile_;
  SimulationSettings settings_;
  GenotypeBounds bounds_;
  double evaluationTime_ = 30;
  Protocol protocol_ = Protocol::thesis();
  EvaluationSetup evaluation_;
  GaitModelPtr gaitModel_;
  std::vector<int> setOfModule_;  // by module index
  std::vector<GaitTable::Key> setKeys_;
  std::uint64_t configuration_ = 0;
  int parameterSets_ = 0;
  RobotPtr robot_;
  // Speed of x on ground k (its pool).
  double speedOn(size_t ground, const pagmo::vector_double& x) const;
  RunResult runOn(size_t ground, const pagmo::vector_double& x) const;

  MujocoModelPtr model_;                                // immutable, shared by copies and threads (the first ground's)
  std::vector<std::shared_ptr<SimulationPool>> pools_;  // per ground, shared by the problem's copies
};

// Speed in m/s of an open-loop genotype (by module index) from the simulation's current state (a
// fresh or reset simulation: the start pose) over `evaluationTime`.
double openLoopSpeed(MujocoSimulation& simulation, const Genotype& genotype, double evaluationTime);
RunResult openLoopRun(MujocoSimulation& simulation, const Genotype& genotype, double evaluationTime);

// The hormone controller of a robot whose modules carry one keyed gait (its only table).
std::unique_ptr<HormoneController> keyedHormoneController(const RobotPtr& robot, const KeyedGait& gait,
                                                          const GaitModelPtr& model,
                                                          const TransportSettings& transport);
// Speed in m/s of a gait keyed for the hormone controller (one table), run with its gait model on
// `transport` from the simulation's current state.
double hormoneSpeed(MujocoSimulation& simulation, const RobotPtr& robot, const KeyedGait& gait,
                    const GaitModelPtr& model, const TransportSettings& transport, double evaluationTime);
RunResult hormoneRun(MujocoSimulation& simulation, const RobotPtr& robot, const KeyedGait& gait,
                     const GaitModelPtr& model, const TransportSettings& transport, double evaluationTime);
// A score of `fitness` as people read it (cm/s for a speed) from pagmo's objective value.
double displayedScore(const Fitness& fitness, double objective);

}  // namespace hormodular

BOOST_CLASS_VERSION(hormodular::GaitProblem, 7)
BOOST_CLASS_VERSION(hormodular::GenotypeBounds, 1)

PAGMO_S11N_PROBLEM_EXPORT_KEY(hormodular::GaitProblem)
