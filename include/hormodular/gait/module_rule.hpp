// SPDX-License-Identifier: GPL-3.0-or-later
// A module rule (`--gait-model rule:FILE`, docs/gaits.md "A learned rule"): one small network whose
// weights every module shares. Each module feeds it what the tree protocol told it about its place
// (RuleInputs) and gets its own oscillator parameters: amplitude, offset, phase lag to its parent
// and coupling strength; the robot's frequency is one more weight. The root's phase is 0 and every
// other module's is its parent's plus its lag, carried outwards in the TreeHead hormones, so the
// modules need no table and no central computer.
//
// The network (version 1): y = W_out · tanh(W_hidden · x + b_hidden) + W_skip · x + b_out, with
// H hidden units (0..kMaxRuleHidden; 0 is a linear rule), then
//   A = 90° · σ(y_A),  O = 60° · tanh(y_O),  lag = 180° · tanh(y_lag),  K = 20/s · σ(y_K),
//   f = 0.25 + 1.75 · σ(w_f) Hz.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hormodular/gait/gait_model.hpp"
#include "hormodular/topology/connector.hpp"
#include "hormodular/topology/orientation.hpp"

namespace hormodular {

inline constexpr int kRuleVersion = 1;
inline constexpr int kRuleInputCount = 18;
inline constexpr int kRuleOutputCount = 4;
inline constexpr int kMaxRuleHidden = 32;

// The inputs' names in the network's order (a rule file's `inputs` line).
const std::array<const char*, kRuleInputCount>& ruleInputNames();
// The outputs' names in order: amplitude, offset, lag, coupling.
const std::array<const char*, kRuleOutputCount>& ruleOutputNames();

// What a module knows about its place once the tree protocol has settled.
struct RulePlace {
  bool root = false;
  int children = 0;       // used connectors other than the parent's
  int subtreeHeight = 0;  // edges from this module to the farthest module below it
  int restHeight = 0;     // edges from this module to the farthest module through its parent (root: 0)
  std::optional<Connector> parentConnector;  // the parent's connector this module hangs from
  std::optional<Connector> ownConnector;     // this module's connector bolted to the parent
  int rotation = 0;                          // the mating rotation, quarter turns
  Orientation orientation;                   // the IMU's, at the start
  bool operator==(const RulePlace&) const = default;
};

using RuleInputs = std::array<double, kRuleInputCount>;
RuleInputs ruleInputs(const RulePlace& place);

struct RuleOutputs {
  double amplitudeDeg = 0;
  double offsetDeg = 0;
  double lagDeg = 0;    // to the parent's phase
  double coupling = 0;  // 1/s
};

class ModuleRule {
 public:
  // Zero weights: every module swings 45° about 0 in phase with its parent at 1.125 Hz.
  explicit ModuleRule(int hidden = 0);
  // From a parameter vector in parameterOrder(): throws Error when its size is not parameterCount(hidden)
  // or a weight is not finite.
  static ModuleRule fromParameters(int hidden, std::span<const double> parameters);
  static int parameterCount(int hidden);

  int hidden() const { return hidden_; }
  const std::vector<double>& parameters() const { return parameters_; }
  double frequencyHz() const;
  RuleOutputs evaluate(const RuleInputs& inputs) const;
  RuleOutputs evaluate(const RulePlace& place) const { return evaluate(ruleInputs(place)); }

  // The rule file: `comment` (any number of lines) is written as '#' lines at the top. Numbers are
  // written exactly (they read back to the same bits).
  std::string text(const std::string& comment = {}) const;
  // Throws Error naming `fileName` and the line: a wrong version, an unknown field, a row of the
  // wrong size, a weight that is not a finite number, a missing or repeated row.
  static ModuleRule parse(const std::string& text, const std::string& fileName);
  static ModuleRule load(const std::filesystem::path& file);

  bool operator==(const ModuleRule&) const = default;

 private:
  int hidden_ = 0;
  std::vector<double> parameters_;  // frequency, then each hidden unit's row, then each output's row
};

using ModuleRulePtr = std::shared_ptr<const ModuleRule>;

// The round-3 default gait as a rule (linear): 50° about 0 at 1.5 Hz, the phase +60° from the
// parent's front, −60° from its back, +90° from its left, −90° from its right. evolve-rule starts here.
ModuleRule travellingWaveRule();
// The rule every module runs where no table matches (gaits/default-rule.txt, compiled in).
const ModuleRulePtr& shippedRule();
// The shipped rule file's text, as compiled in.
const std::string& shippedRuleText();

// `--gait-model rule:FILE`: every module runs the rule, whatever the gait tables say, on the cpg
// oscillator (its columns are cpg's; K is the rule's output).
class RuleGaitModel final : public GaitModel {
 public:
  RuleGaitModel(ModuleRulePtr rule, std::string file);
  std::string name() const override { return "rule:" + file_; }
  std::string help() const override;
  std::vector<GaitColumn> extraColumns() const override;
  std::unique_ptr<Oscillator> make(const OscillatorParams& params, double frequencyHz,
                                   std::optional<double> startPhase) const override;
  const ModuleRulePtr& rule() const { return rule_; }
  const std::string& file() const { return file_; }

 private:
  ModuleRulePtr rule_;
  std::string file_;
};
inline constexpr const char* kRuleSpecHelp =
    "rule:FILE: a learned module rule (docs/gaits.md), every module its own A O Phi K";

// A gait model by what a user typed: "rule:FILE" loads FILE (errors name it and the line), another
// name is looked up in gaitModels(); errors start with `context` ("--gait-model").
GaitModelPtr gaitModelOf(const std::string& spec, const std::string& context = {});
// The rule a gait model runs in every module (RuleGaitModel), or nullptr.
const ModuleRule* ruleOf(const GaitModel& model);
// The oscillator parameters a rule's outputs give under `model` (its extra columns: K the rule's
// coupling, the others their defaults), at phase `phaseDeg`.
OscillatorParams ruleParams(const GaitModel& model, const RuleOutputs& outputs, double phaseDeg);

}  // namespace hormodular
