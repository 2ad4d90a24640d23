// SPDX-License-Identifier: GPL-3.0-or-later
// hormodular._core's rule training and rule files: run_rule_evolution (hormodular.evolve_rule) and
// the rule's file, parameters and outputs (hormodular.Rule).
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <thread>

#include "hormodular/evolve/evolution.hpp"
#include "hormodular/files.hpp"
#include "python/study_bindings.hpp"
#include "rules/rule_evolution.hpp"
#include "util/json_input.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace hormodular::python {

namespace {

using app::OptionStyle;

// A number of a Python option (a float: rules.py made it one).
double numberOption(const py::dict& options, const char* key) {
  return options[key].cast<double>();
}

RuleEvolutionConfig configOf(const py::dict& o) {
  RuleEvolutionConfig c;
  for (const auto& f : o["bodies"].cast<std::vector<std::string>>()) c.bodyFiles.push_back(f);
  for (const auto& f : o["test_bodies"].cast<std::vector<std::string>>()) c.testBodyFiles.push_back(f);
  if (!o["random_bodies"].is_none())
    c.randomBodies = parseRandomBodies(o["random_bodies"].cast<std::string>(), "random_bodies");
  if (!o["random_test_bodies"].is_none())
    c.randomTestBodies = parseRandomBodies(o["random_test_bodies"].cast<std::string>(), "random_test_bodies");
  // Checked as doubles first (validate() names them), so that nan, -1 or 1e300 never reach a cast.
  const auto whole = [&](const char* key, const NumberRule& rule) {
    const double value = numberOption(o, key);
    checkNumber(value, rule, {}, key);
    return value;
  };
  c.hidden = static_cast<int>(whole("hidden", NumberRule::wholeBetween(0, kMaxRuleHidden)));
  c.population = static_cast<unsigned>(whole("population", NumberRule::wholeBetween(5, 10000)));
  c.generations = static_cast<unsigned>(whole("generations", generationsRule()));
  c.seed = static_cast<unsigned>(whole("seed", seedRule()));
  c.evaluationTime = numberOption(o, "eval_time");
  c.sigma = numberOption(o, "sigma");
  c.aggregate = parseRuleAggregate(o["aggregate"].cast<std::string>(), "aggregate");
  if (!o["start"].is_none()) c.from = o["start"].cast<std::string>();
  c.validate(OptionStyle::Python);
  return c;
}

py::dict recordDict(const RuleGenerationRecord& r, unsigned generations) {
  return py::dict("generation"_a = r.generation, "generations"_a = generations, "evaluations"_a = r.evaluations,
                  "best_cm_s"_a = r.best, "mean_cm_s"_a = r.mean, "worst_cm_s"_a = r.worst, "median_cm_s"_a = r.median,
                  "test_mean_cm_s"_a = r.testMean, "test_median_cm_s"_a = r.testMedian, "elapsed_s"_a = r.elapsed);
}

ModuleRule ruleOf(int hidden, const std::vector<double>& parameters) {
  return ModuleRule::fromParameters(hidden, parameters);
}

py::dict outputsDict(const RuleOutputs& o) {
  return py::dict("amplitude_deg"_a = o.amplitudeDeg, "offset_deg"_a = o.offsetDeg, "lag_deg"_a = o.lagDeg,
                  "coupling"_a = o.coupling);
}

}  // namespace

void bindRules(py::module_& m, InterruptibleRunner runInterruptibly) {
  m.def(
      "run_rule_evolution",
      [runInterruptibly](const std::string& out, const std::string& resume, const py::dict& options, bool force,
                         std::optional<double> workers, const py::object& progress) {
        unsigned threads = std::max(1u, std::thread::hardware_concurrency());
        if (workers) {
          checkNumber(*workers, NumberRule::wholeBetween(1, 1024), {}, "workers");
          threads = static_cast<unsigned>(*workers);
        }
        Diagnostics notes;
        std::optional<RuleEvolution> run;
        if (!resume.empty()) {
          const std::filesystem::path runFile = std::filesystem::path(resume) / "run.json";
          if (!std::filesystem::is_regular_file(runFile))
            throw Error("resume: " + resume + ": no rule-evolution run there (no run.json)");
          RuleEvolutionConfig given =
              ruleRunConfig(parseJson(readTextFile(runFile), runFile.string()), runFile.string());
          if (!options["generations"].is_none()) {
            const double generations = options["generations"].cast<double>();
            checkNumber(generations, generationsRule(), {}, "generations");
            if (generations < given.generations)
              throw Error("generations: the run in " + resume + " was asked for " + std::to_string(given.generations) +
                          "; it can be given more, not fewer");
            given.generations = static_cast<unsigned>(generations);
          }
          run.emplace(RuleEvolution::resume(resume, threads, given, OptionStyle::Python));
        } else {
          run.emplace(RuleEvolution::create(out, configOf(options), force, threads, &notes));
        }
        std::function<void(const RuleGenerationRecord&)> onGeneration;
        const unsigned generations = run->config().generations;
        if (!progress.is_none())
          onGeneration = [&progress, generations](const RuleGenerationRecord& r) {
            py::gil_scoped_acquire acquire;
            progress(recordDict(r, generations));
          };
        std::atomic<bool> stop{false};  // Ctrl-C: the walks in hand finish, the run can resume
        runInterruptibly(stop, [&] { run->run(onGeneration, &stop); });
        std::vector<std::string> warnings;
        for (const auto& n : notes) warnings.push_back(n.message);
        return warnings;
      },
      "out"_a, "resume"_a, "options"_a, "force"_a, "workers"_a, "progress"_a);
  m.def(
      "rule_parse",
      [](const std::string& text, const std::string& file) {
        const ModuleRule rule = ModuleRule::parse(text, file);
        return py::make_tuple(rule.hidden(), rule.parameters());
      },
      "text"_a, "file"_a);
  m.def(
      "rule_text",
      [](int hidden, const std::vector<double>& parameters, const std::string& comment) {
        return ruleOf(hidden, parameters).text(comment);
      },
      "hidden"_a, "parameters"_a, "comment"_a);
  m.def(
      "rule_frequency_hz",
      [](int hidden, const std::vector<double>& parameters) { return ruleOf(hidden, parameters).frequencyHz(); },
      "hidden"_a, "parameters"_a);
  m.def(
      "rule_evaluate",
      [](int hidden, const std::vector<double>& parameters, const std::vector<double>& inputs) {
        if (inputs.size() != kRuleInputCount)
          throw Error("inputs: a rule takes " + std::to_string(kRuleInputCount) + " inputs, not " +
                      std::to_string(inputs.size()));
        RuleInputs x{};
        std::copy(inputs.begin(), inputs.end(), x.begin());
        return outputsDict(ruleOf(hidden, parameters).evaluate(x));
      },
      "hidden"_a, "parameters"_a, "inputs"_a);
  m.def(
      "rule_inputs",
      [](bool root, int children, int subtreeHeight, int restHeight, std::optional<Connector> parentConnector,
         std::optional<Connector> ownConnector, int rotation, const std::tuple<int, int, int>& orientation) {
        RulePlace place;
        place.root = root;
        place.children = children;
        place.subtreeHeight = subtreeHeight;
        place.restHeight = restHeight;
        place.parentConnector = parentConnector;
        place.ownConnector = ownConnector;
        place.rotation = rotation;
        place.orientation = Orientation{std::get<0>(orientation), std::get<1>(orientation), std::get<2>(orientation)};
        const RuleInputs x = ruleInputs(place);
        return std::vector<double>(x.begin(), x.end());
      },
      "root"_a, "children"_a, "subtree_height"_a, "rest_height"_a, "parent_connector"_a, "own_connector"_a,
      "rotation"_a, "orientation"_a);
  m.def("rule_input_names", [] {
    std::vector<std::string> names(ruleInputNames().begin(), ruleInputNames().end());
    return names;
  });
  m.def(
      "rule_parameter_count", [](int hidden) { return ModuleRule::parameterCount(hidden); }, "hidden"_a);
  m.def("shipped_rule_text", [] { return shippedRuleText(); });
}

}  // namespace hormodular::python
