// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/gait/module_rule.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "hormodular/error.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular {

extern const char* const kShippedRuleText;  // generated from gaits/default-rule.txt

namespace {

constexpr int kUnitRow = kRuleInputCount + 1;  // the inputs' weights, then the bias
constexpr int outputRow(int hidden) {
  return hidden + kRuleInputCount + 1;  // hidden units', then the skip weights, then the bias
}
constexpr double kHeightScale = 8;  // heights are divided by this (a tree of 250 modules is rarely deeper)
constexpr double kChildrenScale = 3;
constexpr const char* kRuleFields =
    "hormodular-rule, inputs, hidden, frequency, unit, amplitude, offset, lag, coupling";

double sigmoid(double y) {
  return 1 / (1 + std::exp(-y));
}

std::string hiddenWords(int hidden) {
  return std::to_string(hidden) + " hidden unit" + (hidden == 1 ? "" : "s");
}

}  // namespace

const std::array<const char*, kRuleInputCount>& ruleInputNames() {
  static const std::array<const char*, kRuleInputCount> names{
      "root",       "leaf",         "children",     "subtree_height", "rest_height", "from_front",
      "from_right", "from_back",    "from_left",    "by_front",       "by_right",    "by_back",
      "by_left",    "rotation_cos", "rotation_sin", "up_x",           "up_y",        "up_z"};
  return names;
}

const std::array<const char*, kRuleOutputCount>& ruleOutputNames() {
  static const std::array<const char*, kRuleOutputCount> names{"amplitude", "offset", "lag", "coupling"};
  return names;
}

namespace {
// The `inputs` line must name version 1's inputs in order: a rule for other inputs is another rule.
std::optional<std::string> inputNamesProblem(std::istringstream& words) {
  std::string expected, given;
  for (const char* name : ruleInputNames()) expected += std::string(expected.empty() ? "" : " ") + name;
  for (std::string word; words >> word;) given += (given.empty() ? "" : " ") + word;
  if (given == expected) return std::nullopt;
  return "inputs \"" + given + "\" are not version " + std::to_string(kRuleVersion) + "'s inputs \"" + expected + "\"";
}
}  // namespace

RuleInputs ruleInputs(const RulePlace& place) {
  RuleInputs x{};
  x[0] = place.root ? 1 : 0;
  x[1] = place.children == 0 ? 1 : 0;
  x[2] = place.children / kChildrenScale;
  x[3] = place.subtreeHeight / kHeightScale;
  x[4] = place.restHeight / kHeightScale;
  if (place.parentConnector) x[5 + code(*place.parentConnector)] = 1;
  if (place.ownConnector) x[9 + code(*place.ownConnector)] = 1;
  if (!place.root) {
    const double angle = place.rotation * std::numbers::pi / 2;
    x[13] = std::round(std::cos(angle));
    x[14] = std::round(std::sin(angle));
  }
  // The world's vertical (z) in the module's frame: the bottom row of module → world.
  const Rotation r = place.orientation.rotation();
  for (int i = 0; i < 3; ++i) x[15 + i] = r.m[2][i];
  return x;
}

ModuleRule::ModuleRule(int hidden) : hidden_(hidden), parameters_(parameterCount(hidden), 0.0) {}

int ModuleRule::parameterCount(int hidden) {
  if (hidden < 0 || hidden > kMaxRuleHidden)
    throw Error("a rule has 0 to " + std::to_string(kMaxRuleHidden) + " hidden units, not " + std::to_string(hidden));
  return 1 + hidden * kUnitRow + kRuleOutputCount * outputRow(hidden);
}

ModuleRule ModuleRule::fromParameters(int hidden, std::span<const double> parameters) {
  ModuleRule rule(hidden);
  if (static_cast<int>(parameters.size()) != parameterCount(hidden))
    throw Error("a rule with " + hiddenWords(hidden) + " has " + std::to_string(parameterCount(hidden)) +
                " parameters, not " + std::to_string(parameters.size()));
  for (size_t i = 0; i < parameters.size(); ++i)
    if (!std::isfinite(parameters[i]))
      throw Error("rule parameter " + std::to_string(i) + " is " + formatNumber(parameters[i]) +
                  ", not a finite number");
  rule.parameters_.assign(parameters.begin(), parameters.end());
  return rule;
}

double ModuleRule::frequencyHz() const {
  return 0.25 + 1.75 * sigmoid(parameters_[0]);
}

RuleOutputs ModuleRule::evaluate(const RuleInputs& x) const {
  std::array<double, kMaxRuleHidden> h{};
  const double* p = parameters_.data() + 1;
  for (int u = 0; u < hidden_; ++u, p += kUnitRow) {
    double sum = p[kRuleInputCount];
    for (int i = 0; i < kRuleInputCount; ++i) sum += p[i] * x[i];
    h[u] = std::tanh(sum);
  }
  std::array<double, kRuleOutputCount> y{};
  for (int o = 0; o < kRuleOutputCount; ++o, p += outputRow(hidden_)) {
    double sum = p[outputRow(hidden_) - 1];
    for (int u = 0; u < hidden_; ++u) sum += p[u] * h[u];
    for (int i = 0; i < kRuleInputCount; ++i) sum += p[hidden_ + i] * x[i];
    y[o] = sum;
  }
  return {90 * sigmoid(y[0]), 60 * std::tanh(y[1]), 180 * std::tanh(y[2]), 20 * sigmoid(y[3])};
}

std::string ModuleRule::text(const std::string& comment) const {
  std::ostringstream out;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  out << "hormodular-rule " << kRuleVersion << "\ninputs";
  for (const char* name : ruleInputNames()) out << ' ' << name;
  out << "\nhidden " << hidden_ << "\nfrequency " << formatNumber(parameters_[0]) << "\n";
  const auto row = [&](size_t from, int count) {
    for (int i = 0; i < count; ++i) out << ' ' << formatNumber(parameters_[from + i]);
    out << "\n";
  };
  size_t at = 1;
  for (int u = 0; u < hidden_; ++u, at += kUnitRow) {
    out << "unit " << u + 1;
    row(at, kUnitRow);
  }
  for (int o = 0; o < kRuleOutputCount; ++o, at += outputRow(hidden_)) {
    out << ruleOutputNames()[o];
    row(at, outputRow(hidden_));
  }
  return out.str();
}

ModuleRule ModuleRule::parse(const std::string& text, const std::string& fileName) {
  std::istringstream lines(text);
  std::optional<int> version, hidden;
  std::optional<double> frequency;
  bool inputsSeen = false;
  std::vector<std::optional<std::vector<double>>> units, outputs(kRuleOutputCount);
  int number = 0;
  const auto fail = [&](int line, const std::string& message) -> Error { return Error({fileName, line}, message); };
  // `layout` says what the row's numbers are, for the error of a row of the wrong size.
  const auto numbersOf = [&](std::istringstream& words, const std::string& field, size_t count,
                             const std::string& layout) {
    std::vector<double> values;
    for (std::string word; words >> word;) {
      const auto value = parseNumber(word);
      if (!value) throw fail(number, field + ": \"" + word + "\" is not a finite number");
      values.push_back(*value);
    }
    if (values.size() != count)
      throw fail(number, field + " has " + std::to_string(values.size()) + " number" + (values.size() == 1 ? "" : "s") +
                             ", not " + std::to_string(count) + " (" + layout + ")");
    return values;
  };
  const std::string inputsAndBias = std::to_string(kRuleInputCount) + " inputs' weights and a bias";
  for (std::string line; std::getline(lines, line);) {
    ++number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string field;
    if (!(words >> field)) continue;
    if (!version && field != "hormodular-rule")
      throw fail(number, "a rule file starts with \"hormodular-rule " + std::to_string(kRuleVersion) + "\", not \"" +
                             field + "\"");
    if (field == "hormodular-rule") {
      if (version) throw fail(number, "hormodular-rule is given twice");
      std::string word, rest;
      words >> word;
      const auto value = parseNumber(word);
      if (!value || *value != kRuleVersion || words >> rest)
        throw fail(number, "\"hormodular-rule " + word + (rest.empty() ? "" : " " + rest) +
                               "\": this hormodular reads rules of version " + std::to_string(kRuleVersion) +
                               " (docs/spec.md §4.7), not another version");
      version = kRuleVersion;
    } else if (field == "inputs") {
      if (inputsSeen) throw fail(number, "inputs is given twice");
      if (const auto problem = inputNamesProblem(words)) throw fail(number, *problem);
      inputsSeen = true;
    } else if (field == "hidden") {
      if (hidden) throw fail(number, "hidden is given twice");
      std::string word, rest;
      words >> word;
      const auto value = parseNumber(word);
      if (!value || *value != std::floor(*value) || *value < 0 || *value > kMaxRuleHidden || words >> rest)
        throw fail(number, "hidden \"" + word + (rest.empty() ? "" : " " + rest) +
                               "\" is not one whole number of hidden units in [0, " + std::to_string(kMaxRuleHidden) +
                               "]");
      hidden = static_cast<int>(*value);
      units.assign(*hidden, std::nullopt);
    } else if (field == "frequency") {
      if (frequency) throw fail(number, "frequency is given twice");
      frequency = numbersOf(words, "frequency", 1, "it is one weight")[0];
    } else if (field == "unit") {
      if (!hidden) throw fail(number, "unit before hidden: say how many hidden units the rule has first");
      std::string word;
      words >> word;
      const auto value = parseNumber(word);
      if (!value || *value != std::floor(*value) || *value < 1 || *value > *hidden)
        throw fail(number,
                   "unit \"" + word + "\" is not a hidden unit's number in [1, " + std::to_string(*hidden) + "]");
      auto& row = units[static_cast<size_t>(*value) - 1];
      if (row) throw fail(number, "unit " + word + " is given twice");
      row = numbersOf(words, "unit " + word, kUnitRow, "a hidden unit's row holds its " + inputsAndBias);
    } else if (const auto it = std::find(ruleOutputNames().begin(), ruleOutputNames().end(), field);
               it != ruleOutputNames().end()) {
      if (!hidden) throw fail(number, field + " before hidden: say how many hidden units the rule has first");
      auto& row = outputs[it - ruleOutputNames().begin()];
      if (row) throw fail(number, field + " is given twice");
      row = numbersOf(words, field, outputRow(*hidden),
                      "with " + hiddenWords(*hidden) + " an output's row holds " +
                          (*hidden ? "the hidden units' weights, the " : "the ") + inputsAndBias);
    } else {
      throw fail(number, "unknown field \"" + field + "\" (known: " + kRuleFields + ")");
    }
  }
  if (!version) throw fail(0, "not a rule file: it has no \"hormodular-rule 1\" line");
  std::string missing;
  const auto need = [&](bool present, const std::string& what) {
    if (!present) missing += (missing.empty() ? "" : ", ") + what;
  };
  need(inputsSeen, "inputs");
  need(hidden.has_value(), "hidden");
  need(frequency.has_value(), "frequency");
  for (size_t u = 0; u < units.size(); ++u) need(units[u].has_value(), "unit " + std::to_string(u + 1));
  for (int o = 0; o < kRuleOutputCount; ++o) need(outputs[o].has_value(), ruleOutputNames()[o]);
  if (!missing.empty()) throw fail(0, "the rule has no " + missing);
  std::vector<double> parameters{*frequency};
  for (const auto& row : units) parameters.insert(parameters.end(), row->begin(), row->end());
  for (const auto& row : outputs) parameters.insert(parameters.end(), row->begin(), row->end());
  return fromParameters(*hidden, parameters);
}

ModuleRule ModuleRule::load(const std::filesystem::path& file) {
  return parse(readTextFile(file), file.string());
}

ModuleRule travellingWaveRule() {
  ModuleRule linear;
  std::vector<double> p = linear.parameters();
  const int row = outputRow(0);
  p[0] = std::log((1.5 - 0.25) / (2.0 - 1.5));  // f = 1.5 Hz
  p[1 + row - 1] = std::log(50.0 / 40.0);       // A = 50°
  const auto lag = [&](int input, double degrees) { p[1 + 2 * row + input] = std::atanh(degrees / 180); };
  lag(5 + code(Connector::Front), 60);
  lag(5 + code(Connector::Back), -60);
  lag(5 + code(Connector::Left), 90);
  lag(5 + code(Connector::Right), -90);
  p[1 + 3 * row + row - 1] = 0;  // K = 10/s
  return ModuleRule::fromParameters(0, p);
}

const std::string& shippedRuleText() {
  static const std::string text = kShippedRuleText;
  return text;
}

const ModuleRulePtr& shippedRule() {
  static const ModuleRulePtr rule =
      std::make_shared<const ModuleRule>(ModuleRule::parse(shippedRuleText(), "gaits/default-rule.txt (built in)"));
  return rule;
}

RuleGaitModel::RuleGaitModel(ModuleRulePtr rule, std::string file) : rule_(std::move(rule)), file_(std::move(file)) {}

std::string RuleGaitModel::help() const {
  return kRuleSpecHelp;
}

std::vector<GaitColumn> RuleGaitModel::extraColumns() const {
  return CpgGaitModel().extraColumns();
}

std::unique_ptr<Oscillator> RuleGaitModel::make(const OscillatorParams& params, double frequencyHz,
                                                std::optional<double> startPhase) const {
  return CpgGaitModel().make(params, frequencyHz, startPhase);
}

GaitModelPtr gaitModelOf(const std::string& spec, const std::string& context) {
  if (spec.rfind("rule:", 0) == 0) {
    const std::string file = spec.substr(5);
    const std::string where = context.empty() ? spec : context + " " + spec;
    if (file.empty())
      throw Error((context.empty() ? "" : context + ": ") +
                  "\"rule:\" names no file (rule:FILE: a rule file of docs/spec.md §4.7)");
    if (std::filesystem::is_directory(file)) throw Error(where + ": a folder, not a rule file");
    if (!std::filesystem::exists(file)) throw Error(where + ": no such rule file");
    return std::make_shared<const RuleGaitModel>(std::make_shared<const ModuleRule>(ModuleRule::load(file)), file);
  }
  return gaitModels().get(spec, context);
}

const ModuleRule* ruleOf(const GaitModel& model) {
  const auto* rule = dynamic_cast<const RuleGaitModel*>(&model);
  return rule ? rule->rule().get() : nullptr;
}

OscillatorParams ruleParams(const GaitModel& model, const RuleOutputs& outputs, double phaseDeg) {
  OscillatorParams params{outputs.amplitudeDeg, outputs.offsetDeg, phaseDeg};
  for (const GaitColumn& column : model.extraColumns())
    params.extra.push_back(column.name == "K" ? outputs.coupling : column.defaultValue);
  return params;
}

}  // namespace hormodular
