// SPDX-License-Identifier: GPL-3.0-or-later
#include "rules/rule_evolution.hpp"

#include <algorithm>
#include <boost/archive/binary_iarchive.hpp>
#include <boost/archive/binary_oarchive.hpp>
#include <boost/serialization/vector.hpp>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/s11n.hpp>
#include <sstream>
#include <thread>

#include "evolve/for_each_index.hpp"
#include "evolve/run_folder.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/error.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "hormodular/topology/body_variation.hpp"
#include "hormodular/topology/module_overlap.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "hormodular/topology/robot_writer.hpp"
#include "util/json_input.hpp"

namespace hormodular {

namespace fs = std::filesystem;

namespace {

constexpr const char* kCheckpointMagic = "hormodular-rule-checkpoint-1";

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::shared_ptr<SimulationPool> poolOf(const RobotPtr& robot) {
  return std::make_shared<SimulationPool>(MujocoModel::build(robot, SimulationSettings{}));
}

}  // namespace

RuleBody loadRuleBody(const fs::path& file) {
  const std::string xml = readTextFile(file);
  RuleBody body{file.stem().string(), xml, parseRobotXml(xml, file.string(), file.parent_path()).robot, nullptr};
  requireModulesApart(*body.robot, cad::defaultModule());
  body.pool = poolOf(body.robot);
  return body;
}

RuleBody randomRuleBody(const RandomBodies& bodies, int i, const std::string& prefix) {
  const int modules = bodies.modules(i);
  const RobotPtr robot = randomTree(modules, bodies.treeSeed(i), cad::defaultModule());
  char name[64];
  std::snprintf(name, sizeof name, "%s-%02d-%dm", prefix.c_str(), i + 1, modules);
  const std::string xml = robotXml(*robot);
  RuleBody body{name, xml, parseRobotXml(xml, std::string(name) + ".xml", ".").robot, nullptr};
  body.pool = poolOf(body.robot);
  return body;
}

double ruleSpeed(const RuleBody& body, const ModuleRule& rule, double seconds) {
  auto library = std::make_shared<GaitLibrary>();
  library->protocol = Protocol::tree();
  ModuleProgramSetup setup{Protocol::tree(), library};
  setup.gaitModel = std::make_shared<const RuleGaitModel>(std::make_shared<const ModuleRule>(rule), "(training)");
  HormoneController controller(body.robot, setup);
  RunOptions options;
  options.duration = seconds;
  auto simulation = body.pool->acquire();
  return runController(*simulation, controller, options).speed.value_or(0.0);
}

std::vector<double> ruleSpeeds(const std::vector<RuleBody>& bodies, const ModuleRule& rule, double seconds,
                               unsigned workers, const std::atomic<bool>* stop) {
  std::vector<double> speeds(bodies.size());
  forEachIndex(
      bodies.size(), workers, [&] { return [&](size_t i) { speeds[i] = ruleSpeed(bodies[i], rule, seconds); }; }, stop);
  return speeds;
}

double aggregateSpeeds(const std::vector<double>& speeds, RuleAggregate aggregate) {
  if (speeds.empty()) return 0;
  std::vector<double> sorted = speeds;
  std::sort(sorted.begin(), sorted.end());
  if (aggregate == RuleAggregate::Min) return sorted.front();
  if (aggregate == RuleAggregate::Median) {
    const size_t n = sorted.size();
    return n % 2 ? sorted[n / 2] : (sorted[n / 2 - 1] + sorted[n / 2]) / 2;
  }
  double total = 0;
  for (double s : speeds) total += s;
  return total / static_cast<double>(speeds.size());
}

namespace {

// The pagmo problem: minus the aggregate speed of the rule x over the training bodies. Copies share
// the bodies (pagmo copies its problem into the population).
struct RuleProblem {
  std::shared_ptr<const std::vector<RuleBody>> bodies;
  int hidden = 0;
  double seconds = 10;
  RuleAggregate aggregate = RuleAggregate::Mean;
  unsigned workers = 1;
  const std::atomic<bool>* stop = nullptr;
  RuleWalker walker;                                                     // none: the threads
  std::shared_ptr<const std::map<pagmo::vector_double, double>> walked;  // fitnesses the walker found ahead

  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    if (walked)
      if (const auto found = walked->find(x); found != walked->end()) return {found->second};
    const ModuleRule rule = ModuleRule::fromParameters(hidden, x);
    if (walker) return {-aggregateSpeeds(walker({rule}, RuleBodySet::Training).at(0), aggregate)};
    return {-aggregateSpeeds(ruleSpeeds(*bodies, rule, seconds, workers, stop), aggregate)};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const auto n = static_cast<size_t>(ModuleRule::parameterCount(hidden));
    return {pagmo::vector_double(n, -kRuleWeightBound), pagmo::vector_double(n, kRuleWeightBound)};
  }
  std::string get_name() const { return "hormodular module rule"; }
};

// CMA-ES' candidates without walking them: a copy of the algorithm evolved on this problem asks for
// the candidates the real one will ask for (it samples the whole generation before it evaluates).
struct CandidateRecorder {
  std::shared_ptr<std::vector<pagmo::vector_double>> asked;
  int hidden = 0;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    asked->push_back(x);
    return {0.0};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const auto n = static_cast<size_t>(ModuleRule::parameterCount(hidden));
    return {pagmo::vector_double(n, -kRuleWeightBound), pagmo::vector_double(n, kRuleWeightBound)};
  }
};

nlohmann::json bodiesJson(const std::vector<RuleBody>& bodies) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& b : bodies) list.push_back({{"name", b.name}, {"modules", b.robot->moduleCount()}});
  return list;
}

bool ownRunFile(const std::string& name) {
  return name == kRunFile || name == kCheckpointFile || name == "log.csv" || name == "best.rule" ||
         name == "fitness.png" || name == "start.rule" || name == "bodies" || name == FolderLock::kFileName;
}

}  // namespace

struct RuleEvolution::State {
  fs::path folder;
  std::unique_ptr<FolderLock> lock;
  RuleEvolutionConfig config;
  std::shared_ptr<std::vector<RuleBody>> training;
  std::vector<RuleBody> test;
  ModuleRule start;
  unsigned workers = 1;
  unsigned generation = 0;
  double elapsedBefore = 0;
  unsigned long evaluations = 0;
  std::vector<RuleGenerationRecord> log;
  pagmo::algorithm algorithm;
  std::vector<pagmo::vector_double> xs, fits;  // the population
  pagmo::vector_double bestX;
  double bestF = std::numeric_limits<double>::infinity();
  std::shared_ptr<const std::atomic<bool>*> stop = std::make_shared<const std::atomic<bool>*>(nullptr);

  RuleWalker walker;
  std::shared_ptr<const std::map<pagmo::vector_double, double>> walked;

  RuleProblem problem(const std::atomic<bool>* stopFlag) const {
    return RuleProblem{training, config.hidden, config.evaluationTime, config.aggregate, workers, stopFlag,
                       walker,   walked};
  }
  // With a walker: the next generation's candidates walked all at once, into `walked`.
  void walkAhead();
  void loadBodies(Diagnostics* notes);
  // The record's test speeds: `rule` on the test bodies (NaN without any).
  void testSpeeds(const ModuleRule& rule, RuleGenerationRecord& r, const std::atomic<bool>* stopFlag) const {
    r.testMean = r.testMedian = std::numeric_limits<double>::quiet_NaN();
    if (test.empty()) return;
    const auto speeds = walker ? walker({rule}, RuleBodySet::Test).at(0)
                               : ruleSpeeds(test, rule, config.evaluationTime, workers, stopFlag);
    r.testMean = aggregateSpeeds(speeds, RuleAggregate::Mean) * 100;
    r.testMedian = aggregateSpeeds(speeds, RuleAggregate::Median) * 100;
  }
  void writeCheckpoint() const;
  void readCheckpoint();
  void writeOutputs() const;
};

std::pair<std::vector<RuleBody>, std::vector<RuleBody>> loadRuleBodies(const RuleEvolutionConfig& config,
                                                                       Diagnostics* notes) {
  std::vector<RuleBody> training, test;
  for (const auto& f : config.bodyFiles) training.push_back(loadRuleBody(f));
  if (config.randomBodies)
    for (int i = 0; i < config.randomBodies->count; ++i)
      training.push_back(randomRuleBody(*config.randomBodies, i, "train"));
  for (const auto& f : config.testBodyFiles) test.push_back(loadRuleBody(f));
  if (config.randomTestBodies)
    for (int i = 0; i < config.randomTestBodies->count; ++i)
      test.push_back(randomRuleBody(*config.randomTestBodies, i, "test"));
  for (const auto& t : test)
    for (const auto& b : training)
      if (t.xml == b.xml && notes) {
        Diagnostic warning;
        warning.severity = Diagnostic::Severity::Warning;
        warning.message = "test body " + t.name + " is also training body " + b.name +
                          ": its test speed is not a speed on an unseen body";
        notes->push_back(warning);
      }
  return {std::move(training), std::move(test)};
}

void RuleEvolution::State::loadBodies(Diagnostics* notes) {
  auto [trainingBodies, testBodies] = loadRuleBodies(config, notes);
  training = std::make_shared<std::vector<RuleBody>>(std::move(trainingBodies));
  test = std::move(testBodies);
}

void RuleEvolution::State::walkAhead() {
  walked.reset();
  if (!walker) return;
  const auto asked = std::make_shared<std::vector<pagmo::vector_double>>();
  pagmo::population dry{pagmo::problem(CandidateRecorder{asked, config.hidden}), 0u};
  for (size_t i = 0; i < xs.size(); ++i) dry.push_back(xs[i], fits[i]);
  pagmo::algorithm copy = algorithm;
  copy.evolve(dry);
  std::vector<ModuleRule> rules;
  for (const auto& x : *asked) rules.push_back(ModuleRule::fromParameters(config.hidden, x));
  const auto speeds = walker(rules, RuleBodySet::Training);
  auto fitnesses = std::make_shared<std::map<pagmo::vector_double, double>>();
  for (size_t r = 0; r < asked->size(); ++r)
    (*fitnesses)[(*asked)[r]] = -aggregateSpeeds(speeds.at(r), config.aggregate);
  walked = fitnesses;
}

void RuleEvolution::walkWith(RuleWalker walker) {
  state_->walker = std::move(walker);
}

RuleEvolution RuleEvolution::create(const fs::path& folder, const RuleEvolutionConfig& config, bool force,
                                    unsigned workers, Diagnostics* notes, RuleWalker walker) {
  config.validate();
  auto state = std::make_unique<State>();
  state->config = config;
  state->walker = std::move(walker);
  state->workers = std::max(1u, workers);
  state->start = config.from ? ModuleRule::load(*config.from) : travellingWaveRule();
  if (state->start.hidden() != config.hidden) {
    // Widen a smaller start rule with zero weights for the new hidden units: it computes the same.
    if (state->start.hidden() > config.hidden)
      throw Error("--from " + config.from->string() + ": a rule with " + std::to_string(state->start.hidden()) +
                  " hidden units does not fit --hidden " + std::to_string(config.hidden));
    ModuleRule wide(config.hidden);
    std::vector<double> p = wide.parameters();
    const auto& s = state->start.parameters();
    const int h0 = state->start.hidden(), h1 = config.hidden, unit = kRuleInputCount + 1;
    p[0] = s[0];
    for (int u = 0; u < h0; ++u) std::copy_n(s.begin() + 1 + u * unit, unit, p.begin() + 1 + u * unit);
    for (int o = 0; o < kRuleOutputCount; ++o) {
      const auto from = s.begin() + 1 + h0 * unit + o * (h0 + unit);
      const auto to = p.begin() + 1 + h1 * unit + o * (h1 + unit);
      std::copy_n(from, h0, to);
      std::copy_n(from + h0, unit, to + h1);
    }
    state->start = ModuleRule::fromParameters(h1, p);
  }
  state->loadBodies(notes);
  if (fs::exists(folder)) {
    if (!fs::is_directory(folder)) throw Error("--out " + folder.string() + " is not a folder");
    for (const auto& entry : fs::directory_iterator(folder)) {
      const std::string name = entry.path().filename().string();
      if (!ownRunFile(name))
        throw Error("--out " + folder.string() + " holds " + name +
                    ", which no rule-evolution run wrote: give an empty or new folder");
      if (name == kRunFile && !force)
        throw Error("--out " + folder.string() + " holds a run: continue it with --resume " + folder.string() +
                    " or replace it with --force");
    }
  }
  fs::create_directories(folder);
  state->folder = folder;
  state->lock = std::make_unique<FolderLock>(folder);
  fs::create_directories(folder / "bodies");
  for (const auto& b : *state->training) writeFileAtomically(folder / "bodies" / (b.name + ".xml"), b.xml);
  for (const auto& b : state->test) writeFileAtomically(folder / "bodies" / (b.name + ".xml"), b.xml);
  nlohmann::json run = ruleRunJson(config);
  run["training"] = bodiesJson(*state->training);
  run["testing"] = bodiesJson(state->test);
  run["parameters"] = ModuleRule::parameterCount(config.hidden);
  writeFileAtomically(folder / "start.rule", state->start.text("the rule evolve-rule started from"));
  // The start rule fills the first population, so CMA-ES' mean starts there.
  const RuleProblem problem = state->problem(nullptr);
  const pagmo::vector_double x0 = state->start.parameters();
  const pagmo::vector_double f0 = problem.fitness(x0);
  state->xs.assign(config.population, x0);
  state->fits.assign(config.population, f0);
  state->bestX = x0;
  state->bestF = f0[0];
  state->evaluations = 1;
  // Generation 0: the start rule, on the training and the test bodies.
  RuleGenerationRecord start;
  start.evaluations = 1;
  start.best = start.mean = start.worst = start.median = -f0[0] * 100;
  state->testSpeeds(state->start, start, nullptr);
  state->log.push_back(start);
  state->algorithm = pagmo::algorithm(pagmo::cmaes(1, -1, -1, -1, -1, config.sigma, 0, 0, true, true, config.seed));
  // run.json last: a folder holds a run once its checkpoint is there (killed before, it is begun again).
  state->writeCheckpoint();
  state->writeOutputs();
  writeFileAtomically(folder / kRunFile, run.dump(2) + "\n");
  return RuleEvolution(std::move(state));
}

void RuleEvolution::State::writeCheckpoint() const {
  std::ostringstream payload;
  {
    boost::archive::binary_oarchive ar(payload);
    std::vector<double> records;
    for (const auto& r : log)
      records.insert(records.end(), {static_cast<double>(r.generation), static_cast<double>(r.evaluations), r.best,
                                     r.mean, r.worst, r.median, r.testMean, r.testMedian, r.elapsed});
    ar << generation << evaluations << xs << fits << bestX << bestF << records << algorithm;
  }
  writeFramedFile(folder / kCheckpointFile, kCheckpointMagic, payload.str());
}

void RuleEvolution::State::readCheckpoint() {
  const fs::path file = folder / kCheckpointFile;
  const std::string bytes = readFramedFile(file, {kCheckpointMagic}, "a rule-evolution checkpoint");
  std::istringstream in(bytes);
  boost::archive::binary_iarchive ar(in);
  std::vector<double> records;
  ar >> generation >> evaluations >> xs >> fits >> bestX >> bestF >> records >> algorithm;
  log.clear();
  for (size_t i = 0; i + 9 <= records.size(); i += 9)
    log.push_back({static_cast<unsigned>(records[i]), static_cast<unsigned long>(records[i + 1]), records[i + 2],
                   records[i + 3], records[i + 4], records[i + 5], records[i + 6], records[i + 7], records[i + 8]});
}

void RuleEvolution::State::writeOutputs() const {
  std::ostringstream csv;
  csv << "generation,evaluations,best_cm_s,mean_cm_s,worst_cm_s,median_cm_s,test_mean_cm_s,test_median_cm_s,"
         "elapsed_s\n";
  for (const auto& r : log)
    csv << r.generation << ',' << r.evaluations << ',' << formatNumber(r.best) << ',' << formatNumber(r.mean) << ','
        << formatNumber(r.worst) << ',' << formatNumber(r.median) << ','
        << (std::isnan(r.testMean) ? "" : formatNumber(r.testMean)) << ','
        << (std::isnan(r.testMedian) ? "" : formatNumber(r.testMedian)) << ',' << formatNumber(r.elapsed) << "\n";
  writeFileAtomically(folder / "log.csv", csv.str());
  std::ostringstream comment;
  comment << "trained by hormodular evolve-rule (docs/gaits.md): CMA-ES, population " << config.population << ", "
          << generation << " of " << config.generations << " generations, seed " << config.seed << ", "
          << formatNumber(config.evaluationTime) << " s a body, " << ruleAggregateName(config.aggregate) << " over "
          << training->size() << " training bodies";
  if (config.randomBodies) comment << " (--random-bodies " << config.randomBodies->spec() << ")";
  comment << "\nfitness " << formatNumber(-bestF * 100) << " cm/s";
  writeFileAtomically(folder / "best.rule", ModuleRule::fromParameters(config.hidden, bestX).text(comment.str()));
}

RuleEvolution RuleEvolution::resume(const fs::path& folder, unsigned workers,
                                    const std::optional<RuleEvolutionConfig>& given, OptionStyle style) {
  const fs::path runFile = folder / kRunFile;
  if (!fs::is_regular_file(runFile))
    throw Error(spelled("--resume", style) + " " + folder.string() + ": no rule-evolution run there (no run.json)");
  auto state = std::make_unique<State>();
  state->folder = folder;
  state->lock = std::make_unique<FolderLock>(folder);
  state->config = ruleRunConfig(parseJson(readTextFile(runFile), runFile.string()), runFile.string());
  if (given) {
    const nlohmann::json a = ruleRunJson(*given), b = ruleRunJson(state->config);
    for (const auto& [key, value] : b.items())
      if (key != "generations" && a.at(key) != value)
        throw Error(spelled("--resume", style) + " " + folder.string() + ": the run was made with " + key + " " +
                    value.dump() + ", not " + a.at(key).dump() + " (a resumed run continues what it was asked)");
    state->config.generations = std::max(state->config.generations, given->generations);
  }
  state->workers = std::max(1u, workers);
  state->loadBodies(nullptr);
  state->readCheckpoint();
  return RuleEvolution(std::move(state));
}

bool RuleEvolution::holdsRun(const fs::path& folder) {
  return fs::is_regular_file(folder / kRunFile);
}

void RuleEvolution::run(const std::function<void(const RuleGenerationRecord&)>& onGeneration,
                        const std::atomic<bool>* stop) {
  State& s = *state_;
  const auto started = std::chrono::steady_clock::now();
  const double before = s.log.empty() ? 0 : s.log.back().elapsed;
  while (s.generation < s.config.generations) {
    if (stop && *stop) throw Error("stopped after generation " + std::to_string(s.generation));
    s.walkAhead();
    pagmo::population pop{pagmo::problem(s.problem(stop)), 0u};
    for (size_t i = 0; i < s.xs.size(); ++i) pop.push_back(s.xs[i], s.fits[i]);
    pop = s.algorithm.evolve(pop);
    s.xs = pop.get_x();
    s.fits = pop.get_f();
    s.evaluations += s.xs.size();
    std::vector<double> speeds;
    for (const auto& f : s.fits) speeds.push_back(-f[0] * 100);
    const size_t best = static_cast<size_t>(std::max_element(speeds.begin(), speeds.end()) - speeds.begin());
    if (s.fits[best][0] < s.bestF) {
      s.bestF = s.fits[best][0];
      s.bestX = s.xs[best];
    }
    ++s.generation;
    RuleGenerationRecord r;
    r.generation = s.generation;
    r.evaluations = s.evaluations;
    r.best = speeds[best];
    r.worst = *std::min_element(speeds.begin(), speeds.end());
    r.mean = aggregateSpeeds(speeds, RuleAggregate::Mean);
    r.median = aggregateSpeeds(speeds, RuleAggregate::Median);
    s.testSpeeds(ModuleRule::fromParameters(s.config.hidden, s.xs[best]), r, stop);
    r.elapsed = before + secondsSince(started);
    s.log.push_back(r);
    s.writeCheckpoint();
    s.writeOutputs();
    if (onGeneration) onGeneration(r);
  }
  s.writeOutputs();  // a run killed between its last checkpoint and its outputs
}

RuleEvolution::RuleEvolution(std::unique_ptr<State> state) : state_(std::move(state)) {}
RuleEvolution::RuleEvolution(RuleEvolution&&) noexcept = default;
RuleEvolution::~RuleEvolution() = default;

const RuleEvolutionConfig& RuleEvolution::config() const {
  return state_->config;
}
const std::vector<RuleGenerationRecord>& RuleEvolution::log() const {
  return state_->log;
}
unsigned RuleEvolution::generation() const {
  return state_->generation;
}
ModuleRule RuleEvolution::best() const {
  return ModuleRule::fromParameters(state_->config.hidden, state_->bestX);
}
double RuleEvolution::bestFitness() const {
  return -state_->bestF;
}
const std::vector<RuleBody>& RuleEvolution::trainingBodies() const {
  return *state_->training;
}
const std::vector<RuleBody>& RuleEvolution::testBodies() const {
  return state_->test;
}
const fs::path& RuleEvolution::folder() const {
  return state_->folder;
}

}  // namespace hormodular
