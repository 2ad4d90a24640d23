// SPDX-License-Identifier: GPL-3.0-or-later
// Body evolution (docs/bodies.md): an outer loop over robot bodies, generational (μ + λ) or
// MAP-Elites, in which every body gets its gait learned by the gait evolution (an inner search
// through the hormone controller, the tree protocol discovering the body) and is scored by the best
// gait found. A run lives in a folder: run.json (what it was asked), bodies.sqlite (every body, its
// lineage and result), bodies/B<id>.xml and bodies/B<id>/ (each body and its gait folder), log.csv.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/run_request.hpp"
#include "hormodular/gait/genotype_bounds.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/registry.hpp"
#include "hormodular/robot/fitness.hpp"
#include "hormodular/sim/settings.hpp"
#include "hormodular/topology/body_variation.hpp"

namespace hormodular::bodies {

// What a body is placed by on a MAP-Elites map: one of its whole-number features, with the range
// of its cells for the run's limits.
class BodyDescriptor {
 public:
  virtual ~BodyDescriptor() = default;
  virtual std::string name() const = 0;
  virtual std::string help() const = 0;
  virtual int value(const RobotDescription& body) const = 0;
  // The first and last cell; values outside fall into the nearer end cell.
  virtual std::pair<int, int> range(const BodyLimits& limits) const = 0;
};
using BodyDescriptorRegistry = Registry<BodyDescriptor>;
const BodyDescriptorRegistry& bodyDescriptors();

// The range of a numeric option ("--bodies", "--population", "--batch", "--crossover", "--max-depth",
// "--inner-budget", "--inner-population"), for the CLI, Python and run.json alike.
const NumberRule& bodyNumberRule(const std::string& flag);

struct BodyEvolutionConfig {
  std::string algorithm = "generational";  // generational | map-elites
  unsigned bodies = 100;                   // bodies evaluated in all
  unsigned population = 10;                // μ; also the first batch of MAP-Elites
  unsigned batch = 10;                     // λ: bodies made and evaluated together
  double crossover = 0.2;                  // the share of children made by crossover
  BodyLimits limits;
  std::uint32_t seed = 1;
  std::vector<std::string> startBodies;  // robot XML of --from bodies (their files in run.json)
  std::vector<std::string> startFiles;
  std::vector<std::string> descriptors = {"modules", "limbs"};  // MAP-Elites' two axes
  // The inner search, per body.
  std::string innerAlgorithm = "de";
  unsigned innerBudget = 60;  // evaluations
  unsigned innerPopulation = 10;
  double evaluationTime = 10;
  std::string gaitModel = "cpg";
  Fitness fitness;          // what a body's best gait scores (--fitness; higher is better)
  bool lamarckian = false;  // a child starts its inner search from its parent's gait where keys are shared
  GenotypeBounds bounds;
  SimulationSettings settings;

  // Throws Error naming the option (as the caller spells it) for any value out of range or unknown name.
  void validate(app::OptionStyle style = app::OptionStyle::Cli) const;
  // The same checks, each option named by `named(flag)` (a study file names "--modules"
  // "\"bodies[0].modules\"").
  void validate(const std::function<std::string(const std::string& flag)>& named) const;
  // The inner search's generations after its first population: budget / population − 1.
  unsigned innerGenerations() const;
  nlohmann::json toJson() const;
  static BodyEvolutionConfig fromJson(const nlohmann::json& json, const std::string& file);
};

// --inheritance: "none" is false, "lamarckian" true; nullopt for another word (kInheritanceWords).
std::optional<bool> parseInheritance(const std::string& word);
inline constexpr const char* kInheritanceWords = "none, lamarckian";
// A --from body: its file and text into `config`; an Error naming the file and line when it does not load.
void addStartBody(BodyEvolutionConfig& config, const std::string& file);

// One evaluated body, as the database holds it.
struct BodyRecord {
  int id = 0;             // B<id>, from 1
  int batch = 0;          // 0 for the first bodies
  std::string operation;  // random | given | add | remove | turn | move | crossover
  std::optional<int> parent, otherParent;
  std::string robotXml;
  int modules = 0, limbs = 0, depth = 0;
  bool ok = false;
  std::string failure;  // why a body could not be evaluated (empty when ok)
  double score = 0;     // the fitness as displayed (cm/s for speed); NaN when failed
  unsigned long evaluations = 0;
  std::string signature;    // the tree protocol's signature of the body (hex)
  nlohmann::json gait;      // {"frequency": F, "sets": [{"key": K, "params": [A, O, Φ, …]}…]}
  double seconds = 0;       // CPU wall time of its evaluation (not part of the result)
  double buildSeconds = 0;  // of which building its model and discovering it
};

struct BatchRecord {
  int batch = 0;
  int bodies = 0;             // evaluated so far
  double best = 0, mean = 0;  // over the survivors (generational) or the archive (MAP-Elites), cm/s
  int coverage = 0;           // MAP-Elites cells holding a body (generational: distinct cells reached)
  double qdScore = 0;         // sum of the archive's scores (those above 0)
  double elapsed = 0;         // s since the run started (over resumes)
};

struct Progress {
  int bodiesDone = 0, bodiesTotal = 0;
  double best = 0;
  int coverage = 0;
  double elapsed = 0, eta = 0;
};

// Evaluates bodies elsewhere (MPI ranks): each task (bodyTask() in body_gait.hpp) in, and its result
// (evaluateBodyTask()'s) handed to `done` with the task's index, in any order, one at a time.
using RemoteEvaluator = std::function<void(const std::vector<nlohmann::json>& tasks,
                                           const std::function<void(size_t, const nlohmann::json&)>& done)>;

class BodyEvolution {
 public:
  // A new run in `folder` (refused when it holds anything), or the run there continued.
  static BodyEvolution create(const std::filesystem::path& folder, const BodyEvolutionConfig& config,
                              app::OptionStyle style = app::OptionStyle::Cli);
  static BodyEvolution resume(const std::filesystem::path& folder, app::OptionStyle style = app::OptionStyle::Cli);
  BodyEvolution(BodyEvolution&&) noexcept;
  ~BodyEvolution();

  // Evaluates the remaining bodies on `workers` threads (each body's inner search on one thread, so
  // the result does not depend on the number of workers). `stop`, when it turns true, ends the run
  // after the bodies being evaluated (they are kept).
  // With `remote`, the bodies are evaluated there instead (workers unused).
  void run(unsigned workers, const std::function<void(const Progress&)>& onProgress = {},
           const std::atomic<bool>* stop = nullptr, const RemoteEvaluator& remote = {});

  const BodyEvolutionConfig& config() const;
  const std::filesystem::path& folder() const;
  std::vector<BodyRecord> bodies() const;
  std::vector<BatchRecord> log() const;
  // The best body evaluated so far (nullopt before the first succeeds).
  std::optional<BodyRecord> best() const;

 private:
  struct State;
  explicit BodyEvolution(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// The file and gait folder of body `id` in a run folder.
std::filesystem::path bodyFile(const std::filesystem::path& folder, int id);
std::filesystem::path bodyGaitFolder(const std::filesystem::path& folder, int id);

}  // namespace hormodular::bodies
