// SPDX-License-Identifier: GPL-3.0-or-later
// The generation loop of an evolution run; its folder and checkpoint are run_folder.cpp's, its
// algorithms algorithms.cpp's.
#include "hormodular/evolve/evolution.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <pagmo/algorithm.hpp>
#include <pagmo/population.hpp>
#include <sstream>

#include "evolve/pareto_front.hpp"
#include "evolve/run_folder.hpp"
#include "hormodular/evolve/algorithms.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/keyed_gait.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/topology/module_overlap.hpp"
#include "util/json_input.hpp"

namespace hormodular {

namespace fs = std::filesystem;

NumberRule evaluationTimeRule() {
  return NumberRule::positive(3600, " s");
}
NumberRule populationRule() {
  return NumberRule::wholeBetween(2, 100000);
}
NumberRule generationsRule() {
  return NumberRule::wholeBetween(1, 1000000);
}
NumberRule seedRule() {
  return NumberRule::wholeBetween(0, 4294967295.0);
}

bool parseAggregate(const std::string& text, std::size_t terrains, const std::string& option) {
  if (text != "mean" && text != "min") throw Error(option + ": \"" + text + "\" is not mean or min");
  if (text == "min" && terrains < 2) throw Error(option + ": one terrain has one speed; give several terrains");
  return text == "min";
}

void validateEvolutionConfig(const EvolutionConfig& c) {
  const auto algorithm = evolutionAlgorithms().get(c.algorithm);
  const unsigned minimum = algorithm->minimumPopulation();
  if (c.population < minimum)
    throw Error("a population of " + std::to_string(c.population) + " is too small for " + c.algorithm +
                " (needs at least " + std::to_string(minimum) + ")");
  if (const std::string problem = algorithm->populationProblem(c.population); !problem.empty())
    throw Error("a population of " + std::to_string(c.population) + ": " + problem);
  validateObjectives(c.evaluation.objectives);
  if (algorithm->multiObjective() && c.evaluation.objectives.empty())
    throw Error(c.algorithm + " is an algorithm of several objectives: give them with --objectives");
  if (!algorithm->multiObjective() && !c.evaluation.objectives.empty())
    throw Error(c.algorithm + " optimises one objective: give --objectives an algorithm of several (" +
                namesInWords(multiObjectiveAlgorithms()) + ")");
  checkNumber(c.population, populationRule(), {}, "the population");
  checkNumber(c.generations, generationsRule(), {}, "the number of generations");
  checkNumber(c.evaluationTime, evaluationTimeRule(), {}, "the evaluation time");
  c.bounds.validate();
  c.bounds.checkFits(*gaitModels().get(c.evaluation.gaitModel, "the gait model"));
  c.settings.validate();
}

void validateObjectives(const std::vector<Fitness>& objectives, const std::string& option) {
  if (objectives.empty()) return;
  if (objectives.size() < 2)
    throw Error(option + ": one objective is a --fitness; give two or more, e.g. speed,cost-of-transport");
  for (size_t i = 0; i < objectives.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (objectives[i] == objectives[j]) throw Error(option + ": " + fitnessSpec(objectives[i]) + " is given twice");
}

std::vector<Fitness> parseObjectives(const std::string& text, const std::string& option) {
  if (text.empty())
    throw Error(option + ": the list is empty; give two or more measures, e.g. speed,cost-of-transport");
  std::vector<Fitness> objectives;
  for (const std::string& spec : splitSpec(text, ',')) objectives.push_back(parseFitness(spec, option));
  validateObjectives(objectives, option);
  return objectives;
}

std::string objectivesSpec(const std::vector<Fitness>& objectives) {
  std::string text;
  for (const Fitness& f : objectives) text += (text.empty() ? "" : ",") + fitnessSpec(f);
  return text;
}

std::vector<std::string> multiObjectiveAlgorithms() {
  std::vector<std::string> names;
  for (const auto& a : evolutionAlgorithms().entries())
    if (a->multiObjective()) names.push_back(a->name());
  return names;
}

struct EvolutionRun::RunState {
  std::unique_ptr<FolderLock> lock;  // held while this process owns the run folder
  fs::path folder;
  EvolutionConfig config;
  pagmo::algorithm algorithm;
  pagmo::population population;
  unsigned generation = 0;
  std::vector<GenerationRecord> log;
  double elapsedBefore = 0;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();

  double elapsed() const {
    return elapsedBefore + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  const GaitProblem& problem() const { return *population.get_problem().extract<GaitProblem>(); }

  bool severalObjectives() const { return !config.evaluation.objectives.empty(); }
  // The measure log.csv's best … median and best.genotype are of: the fitness, or the first objective.
  const Fitness& primary() const {
    return severalObjectives() ? config.evaluation.objectives.front() : config.evaluation.fitness;
  }
  // One objective: pagmo's champion (the best ever seen). Several: the front's best in the first.
  std::size_t bestMember() const {
    const auto& f = population.get_f();
    std::size_t best = 0;
    for (std::size_t i = 1; i < f.size(); ++i)
      if (f[i] < f[best]) best = i;
    return best;
  }
  pagmo::vector_double bestX() const {
    return severalObjectives() ? population.get_x()[bestMember()] : population.champion_x();
  }
  double bestObjective() const {
    return severalObjectives() ? population.get_f()[bestMember()][0] : population.champion_f()[0];
  }

  GenerationRecord record() const {
    GenerationRecord r;
    r.generation = generation;
    r.evaluations = population.get_problem().get_fevals();
    const auto f = population.get_f();
    double sum = 0;
    std::vector<double> speeds;
    for (const auto& v : f) {
      const double speed = displayedScore(primary(), v[0]);
      sum += speed;
      speeds.push_back(speed);
    }
    // The best is the lowest score of a lower-is-better fitness (a cost of transport).
    const auto [least, most] = std::minmax_element(speeds.begin(), speeds.end());
    const bool lower = primary().definition().lowerIsBetter();
    r.best = lower ? *least : *most;
    r.worst = lower ? *most : *least;
    r.mean = sum / static_cast<double>(f.size());
    std::sort(speeds.begin(), speeds.end());
    const std::size_t half = speeds.size() / 2;
    r.median = speeds.size() % 2 ? speeds[half] : (speeds[half - 1] + speeds[half]) / 2;
    r.elapsed = elapsed();
    if (severalObjectives()) {
      std::vector<pagmo::vector_double> front;
      for (const std::size_t i : frontMembers(population)) front.push_back(f[i]);
      r.frontSize = static_cast<unsigned>(front.size());
      r.hypervolume = frontHypervolume(front, config.evaluation.objectives);
    }
    return r;
  }

  void writeOutputs() const {
    std::ostringstream csv;
    // The median after the worst, so that readers of round 3's columns by position still work.
    // Several objectives: the front's size and hypervolume after the first objective's columns.
    csv << "generation,evaluations,best_cm_s,mean_cm_s,worst_cm_s,median_cm_s,elapsed_s"
        << (severalObjectives() ? ",front_size,hypervolume\n" : "\n");
    for (const auto& r : log) {
      csv << r.generation << ',' << r.evaluations << ',' << formatNumber(r.best) << ',' << formatNumber(r.mean) << ','
          << formatNumber(r.worst) << ',' << (std::isnan(r.median) ? "" : formatNumber(r.median)) << ','
          << formatNumber(r.elapsed);
      if (severalObjectives()) csv << ',' << r.frontSize << ',' << formatNumber(r.hypervolume);
      csv << "\n";
    }
    writeFileAtomically(folder / "log.csv", csv.str());

    const Genotype best = problem().moduleGenotype(bestX());
    writeGenotype(best, folder / "best.genotype");
    nlohmann::ordered_json summary;
    summary["robot"] = problem().robot()->name();
    summary["algorithm"] = config.algorithm;
    summary["seed"] = config.seed;
    summary["population"] = config.population;
    summary["generations"] = generation;
    summary["generations_planned"] = config.generations;
    summary["evaluations"] = population.get_problem().get_fevals();
    summary["eval_time_s"] = config.evaluationTime;
    summary["bounds"] = config.bounds.toString();
    summary["best_speed_cm_s"] = displayedScore(primary(), bestObjective());
    summary["generation0_best_cm_s"] = log.empty() ? 0.0 : log.front().best;
    summary["wall_time_s"] = log.empty() ? 0.0 : log.back().elapsed;
    summary["best_genotype"] = "best.genotype";
    summary["protocol"] = protocolName(config.protocol);
    summary["gait_model"] = config.evaluation.gaitModel;
    if (!config.evaluation.fitness.isDefault()) summary["fitness"] = fitnessSpec(config.evaluation.fitness);
    if (severalObjectives()) {
      summary["objectives"] = objectivesSpec(config.evaluation.objectives);
      summary["front"] = kFrontFile;
      summary["front_size"] = log.back().frontSize;
      summary["hypervolume"] = log.back().hypervolume;
      writeFront(folder, problem(), population);
    }
    summary["evaluation"] = config.evaluation.closedLoop() ? "hormone controller" : "open loop";
    // The protocol keyed this robot and the folder was checked when the run was made: a gait table
    // that cannot be written now (a full disk) is an error, never a note.
    KeyedGait keyed = keyGenotype(problem().robot(), best, config.protocol);
    keyed.model = problem().gaitModel();
    writeKeyedGait(keyed, folder, GaitFolderKind::Run);
    const auto gaitFiles = gaitOutputs();
    if (!keyed.protocol.usesIndex()) {
      summary["configuration_id"] = keyed.configuration;
    } else {
      summary["configuration"] = signatureText(keyed.configuration);
      summary["gait_index"] = kTreeIndexFile;
    }
    summary["gait_table"] = gaitFiles.at(keyed.protocol.usesIndex() ? 1 : 0).filename().string();
    writeFileAtomically(folder / "summary.json", summary.dump(2) + "\n");
  }

  // The gait files this run writes (its index first for the tree protocol, the table then).
  std::vector<fs::path> gaitOutputs() const {
    KeyedGait keyed = keyedConfiguration(problem().robot(), config.protocol);
    keyed.model = problem().gaitModel();
    return keyedGaitOutputs(keyed, folder);
  }

  void finishGeneration() {
    log.push_back(record());
    writeOutputs();
    writeCheckpoint(folder, {generation, log.empty() ? elapsedBefore : log.back().elapsed, log, algorithm, population});
  }
};

EvolutionRun::EvolutionRun(std::unique_ptr<RunState> state) : state_(std::move(state)) {}
EvolutionRun::EvolutionRun(EvolutionRun&&) noexcept = default;
EvolutionRun::~EvolutionRun() = default;

bool EvolutionRun::holdsRun(const fs::path& folder) {
  return fs::exists(folder / kRunFile) || fs::exists(folder / kCheckpointFile);
}

EvolutionRun EvolutionRun::create(const fs::path& folder, const fs::path& robotFile, const EvolutionConfig& given,
                                  bool force, const pagmo::bfe& evaluator) {
  EvolutionConfig config = given;
  config.evaluation.transport.seed = config.seed;
  validateEvolutionConfig(config);
  const std::string robotXml = readTextFile(robotFile);
  const LoadedRobot loaded = parseRobotXml(robotXml, robotFile.string(), robotFile.parent_path());
  requireModulesApart(*loaded.robot, config.settings.module);
  // Everything that can refuse the run is checked before anything is written: a refused run leaves
  // the folder as it found it (the protocol's keys first, before the folder is even made).
  KeyedGait keyed = keyedConfiguration(loaded.robot, config.protocol);
  keyed.model = gaitModels().get(config.evaluation.gaitModel);
  auto state = std::make_unique<RunState>();
  std::error_code ec;
  if (fs::exists(fs::symlink_status(folder, ec)) && !fs::is_directory(folder, ec))
    throw Error({folder.string(), 0}, "exists and is not a folder");
  const std::vector<fs::path> made = missingFolders(folder);
  fs::create_directories(folder, ec);
  if (ec) throw Error({folder.string(), 0}, "cannot make the run folder: " + ec.message());
  std::vector<fs::path> earlier;
  std::optional<GaitProblem> problem;
  try {
    state->lock = std::make_unique<FolderLock>(folder);
    if (holdsRun(folder)) {
      if (!force)
        throw Error({folder.string(), 0}, "this folder already holds an evolution run: continue it with --resume " +
                                              folder.string() + ", or start over with --force");
      earlier = runOutputs(folder);
    } else {
      for (const auto& entry : fs::directory_iterator(folder))
        if (entry.path().filename() != FolderLock::kFileName)
          throw Error({folder.string(), 0}, "is not empty and holds no evolution run (" +
                                                entry.path().filename().string() +
                                                "); a new run needs a new or empty folder");
    }
    checkGaitFilesFree(keyed, folder, earlier);
    if (!earlier.empty()) removeFront(folder);  // an earlier run's member folders; refused if not only those
    problem.emplace(robotXml, (folder / "robot.xml").string(), config.settings, config.bounds, config.evaluationTime,
                    config.protocol, config.evaluation);
  } catch (...) {
    if (state->lock) state->lock->removeIfCreated();
    for (const auto& f : made) fs::remove(f, ec);  // only an empty folder: the ones made just now
    throw;
  }
  for (const auto& file : earlier) fs::remove(file);
  writeFileAtomically(folder / "robot.xml", robotXml);
  writeFileAtomically(folder / "settings.json", settingsToJson(config.settings));
  writeFileAtomically(folder / kRunFile, configToJson(config, *loaded.robot).dump(2) + "\n");

  state->folder = folder;
  state->config = config;
  state->algorithm = makeAlgorithm(config, evaluator);
  state->population = pagmo::population(pagmo::problem(*problem), evaluator, config.population, config.seed);
  state->generation = 0;
  state->finishGeneration();
  return EvolutionRun(std::move(state));
}

GaitProblem EvolutionRun::problemInFolder(const fs::path& folder) {
  const EvolutionConfig c = readRunConfig(folder);
  return GaitProblem(readTextFile(folder / "robot.xml"), (folder / "robot.xml").string(), c.settings, c.bounds,
                     c.evaluationTime, c.protocol, c.evaluation);
}

EvolutionRun EvolutionRun::resume(const fs::path& folder, const pagmo::bfe& evaluator,
                                  const std::optional<fs::path>& robotFile) {
  auto state = std::make_unique<RunState>();
  if (!fs::exists(folder / kRunFile)) throw Error({folder.string(), 0}, "not an evolution run folder (no run.json)");
  state->lock = std::make_unique<FolderLock>(folder);
  try {
    state->folder = folder;
    state->config = readRunConfig(folder);
    validateEvolutionConfig(state->config);
    const fs::path robotCopy = folder / "robot.xml";
    const std::string robotXml = readTextFile(robotCopy);
    const auto original = parseRobotXml(robotXml, robotCopy.string(), folder).robot;
    if (robotFile) {
      const auto given = loadRobotFile(*robotFile).robot;
      if (robotFingerprint(*given) != robotFingerprint(*original))
        throw Error({robotFile->string(), 0},
                    "this run in " + folder.string() + " was made for another robot (" + original->name() + ")");
    }
    if (!fs::exists(fs::symlink_status(folder / kCheckpointFile))) {
      // Stopped before its first generation was evaluated (killed while the first population ran):
      // run.json holds the whole run, so it starts again from its seed as `create` started it, and
      // goes on to the uninterrupted run's result bit for bit.
      const GaitProblem problem = problemInFolder(folder);
      state->algorithm = makeAlgorithm(state->config, evaluator);
      state->population =
          pagmo::population(pagmo::problem(problem), evaluator, state->config.population, state->config.seed);
      state->generation = 0;
      state->finishGeneration();
      return EvolutionRun(std::move(state));
    }
    Checkpoint checkpoint = readCheckpoint(folder);
    state->generation = checkpoint.generation;
    state->elapsedBefore = checkpoint.elapsed;
    state->log = std::move(checkpoint.log);
    state->algorithm = std::move(checkpoint.algorithm);
    state->population = std::move(checkpoint.population);
    checkCheckpointMatches(state->config, state->population, state->algorithm, state->generation, folder, robotXml,
                           *original);
  } catch (...) {
    state->lock->removeIfCreated();
    throw;
  }
  attachEvaluator(state->config, state->algorithm, evaluator);
  return EvolutionRun(std::move(state));
}

void EvolutionRun::run(const std::function<void(const GenerationRecord&)>& onGeneration) {
  RunState& s = *state_;
  while (s.generation < s.config.generations) {
    s.population = s.algorithm.evolve(s.population);
    ++s.generation;
    s.finishGeneration();
    if (onGeneration) onGeneration(s.log.back());
  }
}

const EvolutionConfig& EvolutionRun::config() const {
  return state_->config;
}
const std::vector<GenerationRecord>& EvolutionRun::log() const {
  return state_->log;
}
unsigned EvolutionRun::generation() const {
  return state_->generation;
}
const GaitProblem& EvolutionRun::problem() const {
  return state_->problem();
}
Genotype EvolutionRun::best() const {
  return problem().moduleGenotype(state_->bestX());
}
double EvolutionRun::bestSpeed() const {
  const double objective = state_->bestObjective();
  return state_->primary().definition().lowerIsBetter() ? objective : -objective;
}
double EvolutionRun::bestShownScore() const {
  return displayedScore(state_->primary(), state_->bestObjective());
}
std::vector<std::vector<double>> EvolutionRun::populationScores() const {
  std::vector<std::vector<double>> scores;
  for (const auto& f : state_->population.get_f())
    scores.push_back(shownScores(f, state_->severalObjectives() ? state_->config.evaluation.objectives
                                                                : std::vector<Fitness>{state_->primary()}));
  return scores;
}
std::vector<std::size_t> EvolutionRun::front() const {
  return state_->severalObjectives() ? frontMembers(state_->population) : std::vector<std::size_t>{};
}
const fs::path& EvolutionRun::folder() const {
  return state_->folder;
}
std::vector<std::string> EvolutionRun::outputs() const {
  std::vector<std::string> files{"log.csv", "best.genotype"};
  for (const auto& file : state_->gaitOutputs()) files.push_back(file.filename().string());
  files.insert(files.end(), {"summary.json", kCheckpointFile});
  if (state_->severalObjectives()) files.insert(files.end(), {kFrontFile, std::string(kFrontFolder) + "/"});
  return files;
}

}  // namespace hormodular
