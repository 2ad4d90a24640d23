// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/evolve/gait_problem.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/keyed_gait.hpp"
#include "hormodular/robot/runner.hpp"

namespace hormodular {

namespace {
void setRange(const std::string& text, double& low, double& high) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos) throw Error("bounds: expected min:max, got \"" + text + "\"");
  auto number = [&](const std::string& s) {
    const auto v = parseNumber(s);
    if (!v) throw Error("bounds: \"" + s + "\" is not a number");
    return *v;
  };
  low = number(text.substr(0, colon));
  high = number(text.substr(colon + 1));
}
}  // namespace

namespace {
// The genes the gait models add ("K" of cpg), in the models' order.
bool isGaitModelGene(const std::string& name) {
  const GaitModels models;
  for (const auto& model : models.names())
    for (const auto& column : models.find(model)->extraColumns())
      if (column.name == name) return true;
  return false;
}
std::string gaitModelGenesText() {
  const GaitModels models;
  std::string text;
  for (const auto& model : models.names())
    for (const auto& column : models.find(model)->extraColumns())
      text += (text.empty() ? "" : ", ") + column.name + " of " + model;
  return text;
}
}  // namespace

Protocol protocolForCheckpoint(const std::string& name) {
  if (const auto protocol = findProtocol(name)) return *protocol;
  throw Error("the checkpoint's run was evolved for the " + name + " protocol, which this program does not know (" +
              protocolNamesText() + ")");
}

GenotypeBounds GenotypeBounds::parse(const std::string& text, GenotypeBounds b) {
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos) throw Error("bounds: expected KEY=min:max, got \"" + item + "\"");
    std::string key = item.substr(0, eq);
    for (char& c : key) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    const std::string range = item.substr(eq + 1);
    if (key == "A")
      setRange(range, b.amplitudeMin, b.amplitudeMax);
    else if (key == "O")
      setRange(range, b.offsetMin, b.offsetMax);
    else if (key == "PHI")
      setRange(range, b.phaseMin, b.phaseMax);
    else if (key == "F")
      setRange(range, b.frequencyMin, b.frequencyMax);
    else if (isGaitModelGene(key)) {
      auto it = std::find_if(b.extra.begin(), b.extra.end(), [&](const Extra& e) { return e.name == key; });
      if (it == b.extra.end()) it = b.extra.insert(b.extra.end(), Extra{key, 0, 0});
      setRange(range, it->min, it->max);
      if (it->min > it->max)
        throw Error("bounds: " + key + " min " + formatNumber(it->min) + " is greater than max " +
                    formatNumber(it->max));
    } else {
      throw Error("bounds: unknown gene \"" + key +
                  "\" (use A, O, PHI, F, or a gait model's own: " + gaitModelGenesText() + ")");
    }
  }
  b.validate();
  return b;
}

std::string GenotypeBounds::toString() const {
  return "A=" + formatNumber(amplitudeMin) + ":" + formatNumber(amplitudeMax) + ",O=" + formatNumber(offsetMin) + ":" +
         formatNumber(offsetMax) + ",PHI=" + formatNumber(phaseMin) + ":" + formatNumber(phaseMax) +
         ",F=" + formatNumber(frequencyMin) + ":" + formatNumber(frequencyMax) + [this] {
           std::string more;
           for (const auto& e : extra) more += "," + e.name + "=" + formatNumber(e.min) + ":" + formatNumber(e.max);
           return more;
         }();
}

std::pair<double, double> GenotypeBounds::rangeOf(const GaitColumn& column) const {
  for (const auto& e : extra)
    if (e.name == column.name) {
      if (!std::isfinite(e.min) || !std::isfinite(e.max) || e.min < column.rule.low || e.max > column.rule.high)
        throw Error("bounds: " + e.name + " (" + column.description + ") must stay within [" +
                    formatNumber(column.rule.low) + ", " + formatNumber(column.rule.high) + "]");
      return {e.min, e.max};
    }
  return {column.rule.low, column.rule.high};
}

void GenotypeBounds::checkFits(const GaitModel& model) const {
  const auto columns = model.extraColumns();
  for (const auto& e : extra) {
    const auto column =
        std::find_if(columns.begin(), columns.end(), [&](const GaitColumn& c) { return c.name == e.name; });
    if (column == columns.end())
      throw Error("bounds: the " + model.name() + " gait model has no gene " + e.name +
                  (columns.empty() ? std::string(" (its genes are A, O, PHI and F)")
                                   : " (its own: " + gaitTableColumnsText(model).substr(11) + ")"));
    rangeOf(*column);
  }
}

void GenotypeBounds::validate() const {
  auto check = [](const char* gene, double low, double high, double lowest, double highest) {
    if (low > high)
      throw Error(std::string("bounds: ") + gene + " min " + formatNumber(low) + " is greater than max " +
                  formatNumber(high));
    if (low < lowest || high > highest)
      throw Error(std::string("bounds: ") + gene + " must stay within [" + formatNumber(lowest) + ", " +
                  formatNumber(highest) + "]");
  };
  check("A", amplitudeMin, amplitudeMax, 0, 90);
  check("O", offsetMin, offsetMax, -90, 90);
  check("PHI", phaseMin, phaseMax, 0, 360);
  check("F", frequencyMin, frequencyMax, 0, 10);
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

Genotype denormalizeGenotype(const Genotype& normalized, const GenotypeBounds& b, const std::string& where) {
  auto map = [&where](double v, double low, double high, const std::string& gene) {
    if (v < -1 || v > 1) throw Error({where, 0}, gene + ": normalised " + formatNumber(v) + " is outside [-1, 1]");
    return low + (v + 1) / 2 * (high - low);
  };
  Genotype g;
  for (size_t i = 0; i < normalized.modules.size(); ++i) {
    const auto& p = normalized.modules[i];
    const std::string module = "module " + std::to_string(i) + " ";
    g.modules.push_back({map(p.amplitude, b.amplitudeMin, b.amplitudeMax, module + "A"),
                         map(p.offset, b.offsetMin, b.offsetMax, module + "O"),
                         map(p.phase, b.phaseMin, b.phaseMax, module + "PHI")});
  }
  g.frequency = map(normalized.frequency, b.frequencyMin, b.frequencyMax, "F");
  return g;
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
  gaitModel_ = GaitModels().find(evaluation_.gaitModel);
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
  model_ = MujocoModel::build(robot_, settings_);
  pool_ = std::make_shared<SimulationPool>(model_);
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

double openLoopSpeed(MujocoSimulation& simulation, const Genotype& genotype, double evaluationTime) {
  OpenLoopController controller(genotype);
  RunOptions options;
  options.duration = evaluationTime;
  options.controlPeriod = simulation.model().settings().timestep;
  return runController(simulation, controller, options).speed.value_or(0.0);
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

double hormoneSpeed(MujocoSimulation& simulation, const RobotPtr& robot, const KeyedGait& gait,
                    const GaitModelPtr& model, const TransportSettings& transport, double evaluationTime) {
  const auto controller = keyedHormoneController(robot, gait, model, transport);
  RunOptions options;
  options.duration = evaluationTime;
  options.controlPeriod = simulation.model().settings().timestep;
  options.communicationPeriod = transport.commPeriod;
  return runController(simulation, *controller, options).speed.value_or(0.0);
}

double GaitProblem::speed(const pagmo::vector_double& x) const {
  if (!model_) throw Error("the gait problem has no robot");
  if (!evaluation_.closedLoop()) return openLoopSpeed(*pool_->acquire(), moduleGenotype(x), evaluationTime_);
  const Genotype sets = decodeGenotype(x, gaitModel_->extraColumns().size());
  KeyedGait gait;
  gait.protocol = protocol_;
  gait.configuration = configuration_;
  gait.frequency = sets.frequency;
  gait.model = gaitModel_;
  for (size_t set = 0; set < setKeys_.size(); ++set) gait.table.set(setKeys_[set], sets.modules.at(set));
  return hormoneSpeed(*pool_->acquire(), robot_, gait, gaitModel_, evaluation_.transport, evaluationTime_);
}

pagmo::vector_double GaitProblem::fitness(const pagmo::vector_double& x) const {
  return {-speed(x)};
}

}  // namespace hormodular

PAGMO_S11N_PROBLEM_IMPLEMENT(hormodular::GaitProblem)
