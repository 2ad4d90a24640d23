// SPDX-License-Identifier: GPL-3.0-or-later
// hormodular._core's body evolution: run_body_evolution (hormodular.evolve_body) and the report.
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <thread>

#include "bodies/body_evolution.hpp"
#include "bodies/body_report.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/files.hpp"
#include "python/study_bindings.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace hormodular::python {

namespace {

using bodies::BodyEvolutionConfig;

// A whole number of a Python option, checked by the CLI's rule under its Python name.
unsigned wholeOption(const py::dict& options, const char* key, const NumberRule& rule) {
  const double value = options[key].cast<double>();
  checkNumber(value, rule, {}, key);
  return static_cast<unsigned>(value);
}

BodyEvolutionConfig configOf(const py::dict& o) {
  BodyEvolutionConfig c;
  c.algorithm = o["algorithm"].cast<std::string>();
  c.bodies = wholeOption(o, "bodies", bodies::bodyNumberRule("--bodies"));
  c.population = wholeOption(o, "population", bodies::bodyNumberRule("--population"));
  c.batch = wholeOption(o, "batch", bodies::bodyNumberRule("--batch"));
  c.crossover = o["crossover"].cast<double>();
  checkNumber(c.crossover, bodies::bodyNumberRule("--crossover"), {}, "crossover");
  const auto modules = o["modules"].cast<std::pair<double, double>>();
  const auto moduleRule = NumberRule::wholeBetween(1, kMaxBodyModules);
  checkNumber(modules.first, moduleRule, {}, "modules (its minimum)");
  checkNumber(modules.second, moduleRule, {}, "modules (its maximum)");
  c.limits.minModules = static_cast<int>(modules.first);
  c.limits.maxModules = static_cast<int>(modules.second);
  c.limits.maxDepth = static_cast<int>(wholeOption(o, "max_depth", bodies::bodyNumberRule("--max-depth")));
  c.seed = wholeOption(o, "seed", seedRule());
  for (const auto& file : o["start"].cast<std::vector<std::string>>()) bodies::addStartBody(c, file);
  c.descriptors = o["descriptors"].cast<std::vector<std::string>>();
  c.innerAlgorithm = o["inner_algorithm"].cast<std::string>();
  c.innerBudget = wholeOption(o, "inner_budget", bodies::bodyNumberRule("--inner-budget"));
  c.innerPopulation = wholeOption(o, "inner_population", bodies::bodyNumberRule("--inner-population"));
  c.evaluationTime = o["eval_time"].cast<double>();
  c.gaitModel = o["gait_model"].cast<std::string>();
  const auto inheritance = o["inheritance"].cast<std::string>();
  const auto lamarckian = bodies::parseInheritance(inheritance);
  if (!lamarckian) throw Error("inheritance: \"" + inheritance + "\" is not one of " + bodies::kInheritanceWords);
  c.lamarckian = *lamarckian;
  if (!o["module"].is_none()) c.settings = withModule(c.settings, o["module"].cast<std::string>());
  c.fitness = parseFitness(o["fitness"].cast<std::string>(), "fitness");
  c.validate(app::OptionStyle::Python);
  return c;
}

py::dict progressDict(const bodies::Progress& p) {
  return py::dict("bodies_done"_a = p.bodiesDone, "bodies"_a = p.bodiesTotal, "best_cm_s"_a = p.best,
                  "elapsed_s"_a = p.elapsed, "eta_s"_a = p.eta);
}

}  // namespace

void bindBodies(py::module_& m, InterruptibleRunner runInterruptibly) {
  m.def(
      "run_body_evolution",
      [runInterruptibly](const std::string& out, const std::string& resume, const py::dict& options,
                         std::optional<double> workers, const py::object& progress) {
        unsigned threads = std::max(1u, std::thread::hardware_concurrency());
        if (workers) {
          checkNumber(*workers, NumberRule::wholeBetween(1, 1024), {}, "workers");
          threads = static_cast<unsigned>(*workers);
        }
        std::optional<bodies::BodyEvolution> run;
        if (!resume.empty())
          run.emplace(bodies::BodyEvolution::resume(resume, app::OptionStyle::Python));
        else
          run.emplace(bodies::BodyEvolution::create(out, configOf(options), app::OptionStyle::Python));
        std::function<void(const bodies::Progress&)> onProgress;
        if (!progress.is_none())
          onProgress = [&progress](const bodies::Progress& p) {
            py::gil_scoped_acquire acquire;
            progress(progressDict(p));
          };
        std::atomic<bool> stop{false};  // Ctrl-C: the bodies being evaluated finish, the run can resume
        runInterruptibly(stop, [&] { run->run(threads, onProgress, &stop); });
      },
      "out"_a, "resume"_a, "options"_a, "workers"_a, "progress"_a);
  m.def(
      "body_report", [](const std::string& folder) { return bodies::bodyReport(folder).dump(); }, "folder"_a);
}

}  // namespace hormodular::python
