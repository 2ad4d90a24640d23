// SPDX-License-Identifier: GPL-3.0-or-later
// Batches of genotypes evaluated in parallel (evaluate), evolution into a run folder (evolve), and
// the genotypes' bounds and files.
#include <algorithm>
#include <filesystem>

#include "evolve_request/evolve_request.hpp"
#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "python/core.hpp"

namespace hormodular::python {
namespace {

std::vector<Genotype> genotypeRows(const py::array_t<double, py::array::c_style | py::array::forcecast>& genotypes,
                                   int modules) {
  if (genotypes.ndim() != 2) throw py::value_error("genotypes: expected an N × D array (one genotype per row)");
  const auto rows = static_cast<size_t>(genotypes.shape(0)), columns = static_cast<size_t>(genotypes.shape(1));
  const auto g = genotypes.unchecked<2>();
  std::vector<Genotype> batch;
  for (size_t r = 0; r < rows; ++r) {
    std::vector<double> genes(columns);
    for (size_t c = 0; c < columns; ++c) genes[c] = g(static_cast<py::ssize_t>(r), static_cast<py::ssize_t>(c));
    batch.push_back(genotypeFromGenes(genes, modules, "genotypes row " + std::to_string(r)));
  }
  return batch;
}

py::array_t<double> evaluate(const RobotHandlePtr& robot,
                             const py::array_t<double, py::array::c_style | py::array::forcecast>& genotypes,
                             double evaluationTime, py::handle workersValue, py::handle settings) {
  checkNumber(evaluationTime, evaluationTimeRule(), {}, "eval_time");
  const int workers = wholeNumber(workersValue, "workers", 1, 1024);
  const std::vector<Genotype> batch = genotypeRows(genotypes, robot->robot->moduleCount());
  const auto pool = robot->pool(settingsOf(settings));
  std::atomic<bool> stop{false};
  const std::vector<double> speeds = interruptible(
      stop, [&] { return evaluateGenotypes(*pool, batch, evaluationTime, static_cast<unsigned>(workers), &stop); });
  py::array_t<double> out(static_cast<py::ssize_t>(speeds.size()));
  auto o = out.mutable_unchecked<1>();
  for (size_t i = 0; i < speeds.size(); ++i) o(static_cast<py::ssize_t>(i)) = 100.0 * speeds[i];  // cm/s
  return out;
}

py::dict generationDict(const GenerationRecord& r) {
  return py::dict("generation"_a = r.generation, "evaluations"_a = r.evaluations, "best_cm_s"_a = r.best,
                  "median_cm_s"_a = r.median, "mean_cm_s"_a = r.mean, "worst_cm_s"_a = r.worst,
                  "elapsed_s"_a = r.elapsed);
}

// A whole number the rule allows, as the CLI's flag takes it (the rule names the keyword).
unsigned wholeArgument(const py::dict& o, const char* key, const NumberRule& rule) {
  const double value = number(o, key);
  checkNumber(value, rule, {}, key);
  return static_cast<unsigned>(value);
}

// evolve's keywords as the evolution's request, the CLI's `hormodular evolve` flags' twin.
app::EvolveRequest evolveRequest(const py::dict& o) {
  app::EvolveRequest r;
  r.style = OptionStyle::Python;
  r.robot = text(o, "robot");
  r.out = text(o, "out");
  r.resume = text(o, "resume");
  r.algorithm = text(o, "algorithm");
  r.population = wholeArgument(o, "population", populationRule());
  r.generations = wholeArgument(o, "generations", generationsRule());
  r.evaluationTime = number(o, "eval_time");
  r.seed = seedOf(o, "seed");
  r.bounds = text(o, "bounds");
  r.protocol = text(o, "protocol");
  r.gaitModel = text(o, "gait_model");
  r.fitness = text(o, "fitness");
  r.transport = transportOf(o);
  r.sim.style = OptionStyle::Python;
  r.sim.given = settingsOf(o["settings"]);
  r.sim.terrains = o["terrains"].cast<std::vector<std::string>>();
  r.aggregate = text(o, "aggregate");
  if (!o["terrain_seeds"].is_none())
    r.terrainSeeds = static_cast<unsigned>(wholeNumber(o["terrain_seeds"], "terrain_seeds", 1, 100));
  r.force = flag(o, "force");
  return r;
}

// A new run in `out`, or the run in `resume` continued; `given`: the keywords the caller changed
// from their defaults (a resumed run refuses those that would change it, as the CLI does).
py::dict evolve(const py::dict& o, const std::vector<std::string>& given,
                const std::function<void(py::dict)>& progress) {
  const app::EvolveRequest request = evolveRequest(o);
  const int workers = wholeNumber(o["workers"], "workers", 1, 1024);
  app::checkNewOrResumed(request);
  std::vector<std::string> givenOptions;
  for (std::string keyword : given) {
    std::replace(keyword.begin(), keyword.end(), '_', '-');
    givenOptions.push_back(keyword == "terrains" ? "terrain" : keyword);
  }
  app::refuseChangesOnResume(request, givenOptions);
  const bool resuming = !request.resume.empty();
  const std::optional<EvolutionConfig> config =
      resuming ? std::nullopt : std::optional(app::evolutionConfig(request, 0));
  if (!resuming) app::checkRunFolderFree(request);
  std::atomic<bool> stop{false};
  ThreadEvaluator evaluator{static_cast<unsigned>(workers), nullptr};
  evaluator.stop = std::shared_ptr<std::atomic<bool>>(&stop, [](std::atomic<bool>*) {});
  std::optional<EvolutionRun> run;
  interruptible(stop, [&] {  // generation 0 is evaluated here
    if (resuming)
      run.emplace(EvolutionRun::resume(
          request.resume, pagmo::bfe(evaluator),
          request.robot.empty() ? std::nullopt : std::optional<std::filesystem::path>(request.robot)));
    else
      run.emplace(EvolutionRun::create(request.out, request.robot, *config, request.force, pagmo::bfe(evaluator)));
    return true;
  });
  auto report = [&](const GenerationRecord& r) {
    if (!progress) return;
    py::gil_scoped_acquire acquire;
    progress(generationDict(r));
  };
  if (!resuming) report(run->log().back());  // generation 0
  interruptible(stop, [&] {
    run->run(report);
    return true;
  });
  py::dict result;
  result["folder"] = run->folder().string();
  result["best_speed_cm_s"] = 100.0 * run->bestSpeed();
  result["generations"] = run->generation();
  result["evaluations"] = run->log().back().evaluations;
  result["best_genotype"] = formatGenotype(run->best());
  result["files"] = run->outputs();  // what the folder holds, as `hormodular evolve` lists it
  py::list log;
  for (const auto& r : run->log()) log.append(generationDict(r));
  result["log"] = log;
  return result;
}

std::pair<py::array_t<double>, py::array_t<double>> defaultBounds(const RobotHandlePtr& robot) {
  const GenotypeBounds b;
  const auto n = static_cast<size_t>(robot->robot->moduleCount());
  py::array_t<double> lower(static_cast<py::ssize_t>(3 * n + 1)), upper(static_cast<py::ssize_t>(3 * n + 1));
  double* lo = lower.mutable_data();
  double* hi = upper.mutable_data();
  for (size_t i = 0; i < n; ++i) {
    const std::array<std::pair<double, double>, 3> genes{
        {{b.amplitudeMin, b.amplitudeMax}, {b.offsetMin, b.offsetMax}, {b.phaseMin, b.phaseMax}}};
    for (size_t g = 0; g < 3; ++g) {
      lo[3 * i + g] = genes[g].first;
      hi[3 * i + g] = genes[g].second;
    }
  }
  lo[3 * n] = b.frequencyMin;
  hi[3 * n] = b.frequencyMax;
  return {lower, upper};
}

void saveGenotype(const std::string& path, const py::array_t<double, py::array::c_style | py::array::forcecast>& genes,
                  bool force) {
  if (genes.ndim() != 1)
    throw py::value_error("genotype: expected one row of 3 × modules + 1 genes (A O Phi per module, then f)");
  const auto size = static_cast<size_t>(genes.size());
  if (size < 4 || (size - 1) % 3 != 0)
    throw Error("genotype: expected 3 × modules + 1 genes (A O Phi per module, then f), got " + std::to_string(size));
  const Genotype genotype = genotypeFromGenes(std::vector<double>(genes.data(), genes.data() + size),
                                              static_cast<int>((size - 1) / 3), "genotype");
  if (!force && std::filesystem::exists(std::filesystem::symlink_status(path)))
    throw Error({path, 0}, "exists: give force=True to replace it");
  OutputFile(path).write(formatGenotype(genotype));
}

}  // namespace

void bindBatchesAndEvolution(py::module_& m) {
  m.def("evaluate", &evaluate);
  m.def("evolve", &evolve);
  m.def("evolve_options", [] {  // by CLI name: the list both faces are checked against
    std::vector<std::pair<std::string, bool>> options;
    for (const auto& o : app::evolveOptions()) options.emplace_back(o.name, o.shapesTheRun);
    return options;
  });
  m.def("default_bounds", &defaultBounds);
  m.def("save_genotype", &saveGenotype);
}

}  // namespace hormodular::python
