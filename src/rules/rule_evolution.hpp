// SPDX-License-Identifier: GPL-3.0-or-later
// Training a module rule (`hormodular evolve-rule`, docs/gaits.md "A learned rule"): CMA-ES over the
// rule's weights, every candidate walking every training body through the hormone controller (tree
// protocol, rule:FILE in every module, discovery included), its fitness the mean (or min, median)
// speed over the set; test bodies, never used for selection, are walked by each generation's best.
// A run lives in a folder: run.json (what it was asked), bodies/ (the training and test bodies as
// robot files), log.csv, best.rule, checkpoint.bin (after every generation: --resume continues bit
// for bit), fitness.png.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/run_request.hpp"
#include "hormodular/gait/module_rule.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/sim/simulation_pool.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular {
using app::OptionStyle;
using app::spelled;

// `--random-bodies N:MIN:MAX:SEED`: N random trees (generate-robot --tree), their sizes spread
// evenly over [MIN, MAX] modules, body i made with the tree seed SEED · 1000 + i.
struct RandomBodies {
  int count = 0, minModules = 5, maxModules = 20;
  unsigned seed = 1;
  std::uint64_t treeSeed(int i) const { return static_cast<std::uint64_t>(seed) * 1000 + static_cast<unsigned>(i); }
  int modules(int i) const;
  std::string spec() const;
  bool operator==(const RandomBodies&) const = default;
};
// Throws Error naming `option` for another form or numbers out of range.
RandomBodies parseRandomBodies(const std::string& text, const std::string& option);

enum class RuleAggregate { Mean, Min, Median };
RuleAggregate parseRuleAggregate(const std::string& text, const std::string& option);
std::string ruleAggregateName(RuleAggregate aggregate);

struct RuleEvolutionConfig {
  std::vector<std::filesystem::path> bodyFiles;  // --bodies
  std::optional<RandomBodies> randomBodies;      // --random-bodies
  std::vector<std::filesystem::path> testBodyFiles;
  std::optional<RandomBodies> randomTestBodies;
  int hidden = 6;
  unsigned population = 16;
  unsigned generations = 40;
  unsigned seed = 1;
  double evaluationTime = 10;  // s per body
  double sigma = 0.05;         // CMA-ES' initial step, a share of the weights' range [-5, 5]
  RuleAggregate aggregate = RuleAggregate::Mean;
  std::optional<std::filesystem::path> from;  // the rule to start from; none: the travelling wave
  // Throws Error naming the option (`style` spells it) for a number out of range or no training body.
  void validate(OptionStyle style = OptionStyle::Cli) const;
};
inline constexpr double kRuleWeightBound = 5;

// One body a rule walks: its robot file's text, the robot and its simulations.
struct RuleBody {
  std::string name;  // "train-03-12m" or the file's stem
  std::string xml;
  RobotPtr robot;
  std::shared_ptr<SimulationPool> pool;
};
RuleBody loadRuleBody(const std::filesystem::path& file);
RuleBody randomRuleBody(const RandomBodies& bodies, int i, const std::string& prefix);

// m/s: the body walking `rule` in every module for `seconds` (hormone controller, tree protocol, ideal transport).
double ruleSpeed(const RuleBody& body, const ModuleRule& rule, double seconds);
// Speeds (m/s) of every body, on `workers` threads; the same numbers for any number of workers.
std::vector<double> ruleSpeeds(const std::vector<RuleBody>& bodies, const ModuleRule& rule, double seconds,
                               unsigned workers, const std::atomic<bool>* stop = nullptr);
double aggregateSpeeds(const std::vector<double>& speeds, RuleAggregate aggregate);

// The two sets of bodies a run walks.
enum class RuleBodySet { Training, Test };
// Walks every rule of `rules` on every body of `set` somewhere else (over MPI ranks: rules/rule_mpi.hpp):
// speeds[r][b] (m/s) must be what ruleSpeed() gives for rules[r] on body b, bit for bit.
using RuleWalker =
    std::function<std::vector<std::vector<double>>(const std::vector<ModuleRule>& rules, RuleBodySet set)>;
// The training and test bodies of a run (create() and resume() load them so); warnings in `notes`.
std::pair<std::vector<RuleBody>, std::vector<RuleBody>> loadRuleBodies(const RuleEvolutionConfig& config,
                                                                       Diagnostics* notes = nullptr);
// A run's options as run.json holds them, and back (Error naming `file` for another format).
nlohmann::json ruleRunJson(const RuleEvolutionConfig& config);
RuleEvolutionConfig ruleRunConfig(const nlohmann::json& run, const std::string& file);

struct RuleGenerationRecord {
  unsigned generation = 0;
  unsigned long evaluations = 0;                     // rules walked over every training body
  double best = 0, mean = 0, worst = 0, median = 0;  // the generation's fitnesses, cm/s
  double testMean = 0, testMedian = 0;               // the generation's best on the test bodies, cm/s (NaN: none)
  double elapsed = 0;                                // s of wall time since the run started (over resumes)
};

class RuleEvolution {
 public:
  // A new run in `folder` (made; refused when it holds files of anything but an earlier rule run unless `force`).
  // `walker`, when set, walks the rules instead of the threads (see walkWith).
  static RuleEvolution create(const std::filesystem::path& folder, const RuleEvolutionConfig& config, bool force,
                              unsigned workers, Diagnostics* notes = nullptr, RuleWalker walker = {});
  // Continues the run in `folder`; `given`, when set, must ask what the run was asked (Error naming the option).
  static RuleEvolution resume(const std::filesystem::path& folder, unsigned workers,
                              const std::optional<RuleEvolutionConfig>& given = std::nullopt,
                              OptionStyle style = OptionStyle::Cli);
  static bool holdsRun(const std::filesystem::path& folder);
  RuleEvolution(RuleEvolution&&) noexcept;
  ~RuleEvolution();

  // From now on every walk goes through `walker` (none: the threads), a whole generation at once: the
  // candidates CMA-ES will ask for are found first on a copy of it, so the run stays what it is.
  void walkWith(RuleWalker walker);
  // Runs the remaining generations, checkpointing after each. `stop` ends it after the generation in hand.
  void run(const std::function<void(const RuleGenerationRecord&)>& onGeneration = {},
           const std::atomic<bool>* stop = nullptr);

  const RuleEvolutionConfig& config() const;
  const std::vector<RuleGenerationRecord>& log() const;
  unsigned generation() const;
  ModuleRule best() const;
  double bestFitness() const;  // m/s
  const std::vector<RuleBody>& trainingBodies() const;
  const std::vector<RuleBody>& testBodies() const;
  const std::filesystem::path& folder() const;

 private:
  struct State;
  explicit RuleEvolution(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace hormodular
