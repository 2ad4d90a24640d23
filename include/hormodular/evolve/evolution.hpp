// SPDX-License-Identifier: GPL-3.0-or-later
// An evolution run in a folder: configuration, log, checkpoints after every generation, results.
#pragma once

#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <pagmo/bfe.hpp>
#include <string>
#include <vector>

#include "hormodular/evolve/gait_problem.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular {

struct EvolutionConfig {
  std::string algorithm = "de";  // de | sade | cmaes | pso_gen | bee_colony
  unsigned population = 40;
  unsigned generations = 16;
  double evaluationTime = 30;
  unsigned seed = 1;
  GenotypeBounds bounds;
  SimulationSettings settings;
  Protocol protocol = Protocol::tree();  // one parameter set per key this protocol gives
  EvaluationSetup evaluation;            // the gait model, and the transport of closed-loop evaluations
};

// How a candidate's speeds on several terrains make its fitness (evolve --aggregate): "mean" or
// "min"; true for min. Throws Error naming `option` for another word, or for min over fewer than two
// terrains (one terrain has one speed).
bool parseAggregate(const std::string& text, std::size_t terrains, const std::string& option);

struct GenerationRecord {
  unsigned generation = 0;
  unsigned long evaluations = 0;
  double best = 0, mean = 0, worst = 0;  // speeds, cm/s
  double median = 0;                     // cm/s; NaN in a log resumed from a round 3 checkpoint
  double elapsed = 0;                    // s of wall time since the run started (over resumes)
  // Several objectives: best … median are the first objective's; the front's size and hypervolume.
  unsigned frontSize = 0;
  double hypervolume = std::nan("");
};

// The documented ranges of a run's numbers, for the options and run.json alike.
NumberRule evaluationTimeRule();  // (0, 3600] s
NumberRule populationRule();      // whole, [2, 100000] (and the algorithm's own minimum)
NumberRule generationsRule();     // whole, [1, 1000000]
NumberRule seedRule();            // whole, [0, 2^32 - 1]

// evolve --objectives "speed,cost-of-transport": two or more fitness measures, none twice; throws
// Error naming `option`.
std::vector<Fitness> parseObjectives(const std::string& text, const std::string& option = "--objectives");
void validateObjectives(const std::vector<Fitness>& objectives, const std::string& option = "--objectives");
std::string objectivesSpec(const std::vector<Fitness>& objectives);  // "speed,cost-of-transport"
std::vector<std::string> multiObjectiveAlgorithms();                 // nsga2, moead and a plugin's

// Throws Error for an unknown algorithm, a population too small for it, numbers out of range.
void validateEvolutionConfig(const EvolutionConfig& config);
std::vector<std::string> knownAlgorithms();

class EvolutionRun {
 public:
  // A new run in `folder`. Refuses a folder that already holds a run unless `force`.
  static EvolutionRun create(const std::filesystem::path& folder, const std::filesystem::path& robotFile,
                             const EvolutionConfig& config, bool force, const pagmo::bfe& evaluator);
  // Continues the run in `folder` from its last checkpoint. `robotFile`, when given, must be the
  // robot the run was made for.
  static EvolutionRun resume(const std::filesystem::path& folder, const pagmo::bfe& evaluator,
                             const std::optional<std::filesystem::path>& robotFile = std::nullopt);
  // The problem a run folder describes (for MPI workers).
  static GaitProblem problemInFolder(const std::filesystem::path& folder);
  // True when `folder` holds a run (its run.json or checkpoint): create() refuses it unless forced.
  static bool holdsRun(const std::filesystem::path& folder);

  EvolutionRun(EvolutionRun&&) noexcept;
  ~EvolutionRun();

  // Runs the remaining generations, checkpointing after each; `onGeneration` sees each record.
  void run(const std::function<void(const GenerationRecord&)>& onGeneration = {});

  const EvolutionConfig& config() const;
  const std::vector<GenerationRecord>& log() const;
  unsigned generation() const;
  Genotype best() const;
  const GaitProblem& problem() const;
  double bestSpeed() const;       // the best score in SI units (m/s for speed): the fitness's, or the first objective's
  double bestShownScore() const;  // the same as reports show it (cm/s for speed)
  // Several objectives: every member's scores as shown (one per objective), and the members on the
  // front in front.csv's order.
  std::vector<std::vector<double>> populationScores() const;
  std::vector<std::size_t> front() const;
  const std::filesystem::path& folder() const;
  // The files the run has written into its folder (log.csv, best.genotype, its gait tables by
  // name, summary.json, checkpoint.bin); pictures are the CLI's.
  std::vector<std::string> outputs() const;

 private:
  struct RunState;  // the run folder, its lock, config, population and algorithm (evolution.cpp)
  explicit EvolutionRun(std::unique_ptr<RunState> state);
  std::unique_ptr<RunState> state_;
};

}  // namespace hormodular
