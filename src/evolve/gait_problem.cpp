// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/evolve/gait_problem.hpp"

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
    else
      throw Error("bounds: unknown gene \"" + key + "\" (use A, O, PHI, F)");
  }
  b.validate();
  return b;
}

std::string GenotypeBounds::toString() const {
  return "A=" + formatNumber(amplitudeMin) + ":" + formatNumber(amplitudeMax) + ",O=" + formatNumber(offsetMin) + ":" +
         formatNumber(offsetMax) + ",PHI=" + formatNumber(phaseMin) + ":" + formatNumber(phaseMax) +
         ",F=" + formatNumber(frequencyMin) + ":" + formatNumber(frequencyMax);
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

std::size_t genotypeDimension(int parameterSets) {
  return 3 * static_cast<std::size_t>(parameterSets) + 1;
}

Genotype decodeGenotype(const pagmo::vector_double& x) {
  Genotype g;
  const size_t modules = (x.size() - 1) / 3;
  for (size_t i = 0; i < modules; ++i) {
    OscillatorParams p{x[3 * i], x[3 * i + 1], x[3 * i + 2]};
    p.amplitude = std::min(p.amplitude, kJointLimitDeg - std::abs(p.offset));  // the documented repair
    g.modules.push_back(p);
  }
  g.frequency = x.back();
  return g;
}

pagmo::vector_double encodeGenotype(const Genotype& g) {
  pagmo::vector_double x;
  for (const auto& p : g.modules) x.insert(x.end(), {p.amplitude, p.offset, p.phase});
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
                         GenotypeBounds bounds, double evaluationTime, Protocol protocol)
    : robotXml_(std::move(robotXml)),
      robotFile_(std::move(robotFile)),
      settings_(settings),
      bounds_(bounds),
      evaluationTime_(evaluationTime),
      protocol_(protocol) {
  bounds_.validate();
  if (!(evaluationTime_ > 0)) throw Error("the evaluation time must be positive");
  build();
}

void GaitProblem::build() {
  robot_ = parseRobotXml(robotXml_, robotFile_, std::filesystem::path(robotFile_).parent_path()).robot;
  const KeySets sets = keySets(protocolKeys(runProtocolDry(robot_, ModuleProgramSetup{protocol_, nullptr}), *robot_));
  setOfModule_ = sets.setOfModule;
  parameterSets_ = sets.count();
  model_ = MujocoModel::build(robot_, settings_);
  pool_ = std::make_shared<SimulationPool>(model_);
}

Genotype GaitProblem::moduleGenotype(const pagmo::vector_double& x) const {
  const Genotype sets = decodeGenotype(x);
  Genotype modules;
  modules.frequency = sets.frequency;
  for (int set : setOfModule_) modules.modules.push_back(sets.modules.at(static_cast<size_t>(set)));
  return modules;
}

std::pair<pagmo::vector_double, pagmo::vector_double> GaitProblem::get_bounds() const {
  if (!robot_) return {{0.0}, {1.0}};
  pagmo::vector_double low, high;
  for (int i = 0; i < parameterSets_; ++i) {
    low.insert(low.end(), {bounds_.amplitudeMin, bounds_.offsetMin, bounds_.phaseMin});
    high.insert(high.end(), {bounds_.amplitudeMax, bounds_.offsetMax, bounds_.phaseMax});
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

double GaitProblem::speed(const pagmo::vector_double& x) const {
  if (!model_) throw Error("the gait problem has no robot");
  return openLoopSpeed(*pool_->acquire(), moduleGenotype(x), evaluationTime_);
}

pagmo::vector_double GaitProblem::fitness(const pagmo::vector_double& x) const {
  return {-speed(x)};
}

}  // namespace hormodular

PAGMO_S11N_PROBLEM_IMPLEMENT(hormodular::GaitProblem)
