// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/evolve/gait_problem.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <sstream>

#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/keyed_gait.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/robot/runner.hpp"

namespace hormodular {

Protocol protocolForCheckpoint(const std::string& name) {
  if (const auto protocol = findProtocol(name)) return *protocol;
  throw Error("the checkpoint's run was evolved for the " + name + " protocol, which this program does not know (" +
              protocolNamesText() + ")");
}

std::size_t genotypeDimension(int parameterSets, std::size_t extraColumns) {
  return (3 + extraColumns) * static_cast<std::size_t>(parameterSets) + 1;
}

Genotype decodeGenotype(const pagmo::vector_double& x, std::size_t extraColumns) {
  Genotype g;
  const size_t width = 3 + extraColumns;
  const size_t modules = (x.size() - 1) / width;
  for (size_t i = 0; i < modules; ++i) {
    const auto at = x.begin() + static_cast<long>(width * i);
    OscillatorParams p{at[0], at[1], at[2], std::vector<double>(at + 3, at + static_cast<long>(width))};
    p.amplitude = std::min(p.amplitude, kJointLimitDeg - std::abs(p.offset));  // the documented repair
    g.modules.push_back(p);
  }
  g.frequency = x.back();
  return g;
}

pagmo::vector_double encodeGenotype(const Genotype& g) {
  pagmo::vector_double x;
  for (const auto& p : g.modules) {
    x.insert(x.end(), {p.amplitude, p.offset, p.phase});
    x.insert(x.end(), p.extra.begin(), p.extra.end());
  }
  x.push_back(g.frequency);
  return x;
}

GaitProblem::GaitProblem(std::string robotXml, std::string robotFile, SimulationSettings settings,
                         GenotypeBounds bounds, double evaluationTime, Protocol protocol, EvaluationSetup evaluation)
    : robotXml_(std::move(robotXml)),
      robotFile_(std::move(robotFile)),
      settings_(settings),
      bounds_(bounds),
      evaluationTime_(evaluationTime),
      protocol_(protocol),
      evaluation_(std::move(evaluation)) {
  bounds_.validate();
  if (!(evaluationTime_ > 0)) throw Error("the evaluation time must be positive");
  build();
}

void GaitProblem::build() {
  robot_ = parseRobotXml(robotXml_, robotFile_, std::filesystem::path(robotFile_).parent_path()).robot;
  gaitModel_ = gaitModels().get(evaluation_.gaitModel);
  bounds_.checkFits(*gaitModel_);
  const ProtocolOutcome outcome = runProtocolDry(robot_, ModuleProgramSetup{protocol_, nullptr});
  const KeySets sets = keySets(protocolKeys(outcome, *robot_));
  setOfModule_ = sets.setOfModule;
  setKeys_ = sets.keys;
  configuration_ = outcome.configuration.value_or(0);
  parameterSets_ = sets.count();
  if (evaluation_.closedLoop() && evaluation_.transport.concurrent() && !protocol_.definition().supportsConcurrent())
    throw Error(
        "the " + protocol_.name() +
        " protocol does not run on the concurrent transport (--loss, --latency-ms, --drift-ppm, --random-phase)");
  pools_.clear();
  for (const Terrain& ground :
       evaluation_.terrains.empty() ? std::vector<Terrain>{settings_.terrain} : evaluation_.terrains) {
    SimulationSettings settings = settings_;
    settings.terrain = ground;
    pools_.push_back(std::make_shared<SimulationPool>(MujocoModel::build(robot_, settings)));
  }
  model_ = pools_.front()->model();
}

Genotype GaitProblem::moduleGenotype(const pagmo::vector_double& x) const {
  const Genotype sets = decodeGenotype(x, gaitModel_ ? gaitModel_->extraColumns().size() : 0);
  Genotype modules;
  modules.frequency = sets.frequency;
  for (int set : setOfModule_) modules.modules.push_back(sets.modules.at(static_cast<size_t>(set)));
  return modules;
}

std::pair<pagmo::vector_double, pagmo::vector_double> GaitProblem::get_bounds() const {
  if (!robot_) return {{0.0}, {1.0}};
  pagmo::vector_double low, high;
  const auto columns = gaitModel_->extraColumns();
  for (int i = 0; i < parameterSets_; ++i) {
    low.insert(low.end(), {bounds_.amplitudeMin, bounds_.offsetMin, bounds_.phaseMin});
    high.insert(high.end(), {bounds_.amplitudeMax, bounds_.offsetMax, bounds_.phaseMax});
    for (const auto& column : columns) {
      const auto [lo, hi] = bounds_.rangeOf(column);
      low.push_back(lo);
      high.push_back(hi);
    }
  }
  low.push_back(bounds_.frequencyMin);
  high.push_back(bounds_.frequencyMax);
  return {low, high};
}

RunResult openLoopRun(MujocoSimulation& simulation, const Genotype& genotype, double evaluationTime) {
  OpenLoopController controller(genotype);
  RunOptions options;
  options.duration = evaluationTime;
  return runController(simulation, controller, options);
}

double openLoopSpeed(MujocoSimulation& simulation, const Genotype& genotype, double evaluationTime) {
  return openLoopRun(simulation, genotype, evaluationTime).speed.value_or(0.0);
}

double displayedScore(const Fitness& fitness, double objective) {
  const FitnessMeasure& measure = fitness.definition();
  return measure.displayScale() * (measure.lowerIsBetter() ? objective : -objective);
}

std::unique_ptr<HormoneController> keyedHormoneController(const RobotPtr& robot, const KeyedGait& gait,
                                                          const GaitModelPtr& model,
                                                          const TransportSettings& transport) {
  auto library = std::make_shared<GaitLibrary>();
  library->protocol = gait.protocol;
  library->gaitModel = model->name();
  library->tables[gait.configuration] = gait.table;
  library->frequencies.set(gait.configuration, gait.frequency);
  ModuleProgramSetup setup{gait.protocol, library};
  setup.gaitModel = model;
  return std::make_unique<HormoneController>(robot, setup, transport);
}

RunResult hormoneRun(MujocoSimulation& simulation, const RobotPtr& robot, const KeyedGait& gait,
                     const GaitModelPtr& model, const TransportSettings& transport, double evaluationTime) {
  const auto controller = keyedHormoneController(robot, gait, model, transport);
  RunOptions options;
  options.duration = evaluationTime;
  options.communicationPeriod = transport.commPeriod;
  return runController(simulation, *controller, options);
}

double hormoneSpeed(MujocoSimulation& simulation, const RobotPtr& robot, const KeyedGait& gait,
                    const GaitModelPtr& model, const TransportSettings& transport, double evaluationTime) {
  return hormoneRun(simulation, robot, gait, model, transport, evaluationTime).speed.value_or(0.0);
}

double GaitProblem::speed(const pagmo::vector_double& x) const {
  if (!model_) throw Error("the gait problem has no robot");
  // --aggregate min: the worst ground's score (the highest for a lower-is-better fitness).
  const bool lower = evaluation_.fitness.definition().lowerIsBetter();
  double total = 0, worst = lower ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  for (size_t ground = 0; ground < pools_.size(); ++ground) {
    const double v = speedOn(ground, x);
    total += v;
    worst = lower ? std::max(worst, v) : std::min(worst, v);
  }
  return evaluation_.aggregateMin ? worst : total / static_cast<double>(pools_.size());
}

RunResult GaitProblem::runOn(size_t ground, const pagmo::vector_double& x) const {
  SimulationPool& pool = *pools_[ground];
  if (!evaluation_.closedLoop()) return openLoopRun(*pool.acquire(), moduleGenotype(x), evaluationTime_);
  return hormoneRun(*pool.acquire(), robot_, keyedGait(x), gaitModel_, evaluation_.transport, evaluationTime_);
}

double GaitProblem::speedOn(size_t ground, const pagmo::vector_double& x) const {
  return evaluation_.fitness.score(runOn(ground, x)).value_or(0.0);
}

KeyedGait GaitProblem::keyedGait(const pagmo::vector_double& x) const {
  if (!robot_) throw Error("the gait problem has no robot");
  const Genotype sets = decodeGenotype(x, gaitModel_->extraColumns().size());
  KeyedGait gait;
  gait.protocol = protocol_;
  gait.configuration = configuration_;
  gait.robotName = robot_->name();
  gait.frequency = sets.frequency;
  gait.model = gaitModel_;
  for (size_t set = 0; set < setKeys_.size(); ++set) gait.table.set(setKeys_[set], sets.modules.at(set));
  return gait;
}

pagmo::vector_double GaitProblem::fitness(const pagmo::vector_double& x) const {
  if (evaluation_.objectives.empty()) {
    const double score = speed(x);
    return {evaluation_.fitness.definition().lowerIsBetter() ? score : -score};
  }
  if (!model_) throw Error("the gait problem has no robot");
  // One run per ground scores every objective; each is aggregated over the grounds as `speed` is.
  const auto& objectives = evaluation_.objectives;
  std::vector<double> total(objectives.size(), 0.0), worst(objectives.size());
  for (size_t ground = 0; ground < pools_.size(); ++ground) {
    const RunResult run = runOn(ground, x);
    for (size_t k = 0; k < objectives.size(); ++k) {
      const bool lower = objectives[k].definition().lowerIsBetter();
      const double v = objectives[k].score(run).value_or(0.0);
      total[k] += v;
      worst[k] = ground == 0 ? v : (lower ? std::max(worst[k], v) : std::min(worst[k], v));
    }
  }
  pagmo::vector_double f;
  for (size_t k = 0; k < objectives.size(); ++k) {
    const double score = evaluation_.aggregateMin ? worst[k] : total[k] / static_cast<double>(pools_.size());
    f.push_back(objectives[k].definition().lowerIsBetter() ? score : -score);
  }
  return f;
}

}  // namespace hormodular

PAGMO_S11N_PROBLEM_IMPLEMENT(hormodular::GaitProblem)
