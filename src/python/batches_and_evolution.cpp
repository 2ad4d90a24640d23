// SPDX-License-Identifier: GPL-3.0-or-later
// Batches of genotypes evaluated in parallel (evaluate), evolution into a run folder (evolve), and
// the genotypes' bounds and files.
#include <filesystem>

#include "app/run_setup.hpp"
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

py::dict evolve(const std::string& robotFile, const py::dict& o, const std::function<void(py::dict)>& progress) {
  EvolutionConfig c;
  c.algorithm = text(o, "algorithm");
  const double population = number(o, "population"), generations = number(o, "generations"),
               evaluationTime = number(o, "eval_time");
  checkNumber(population, populationRule(), {}, "population");
  checkNumber(generations, generationsRule(), {}, "generations");
  checkNumber(evaluationTime, evaluationTimeRule(), {}, "eval_time");
  const int workers = wholeNumber(o["workers"], "workers", 1, 1024);
  c.population = static_cast<unsigned>(population);
  c.generations = static_cast<unsigned>(generations);
  c.evaluationTime = evaluationTime;
  c.seed = static_cast<unsigned>(seedOf(o, "seed"));
  c.settings = settingsOf(o["settings"]);
  for (const auto& spec : o["terrains"].cast<std::vector<std::string>>())
    c.evaluation.terrains.push_back(parseTerrain(spec, "terrain"));
  if (!o["terrain_seeds"].is_none()) {
    const int seeds = wholeNumber(o["terrain_seeds"], "terrain_seeds", 1, 100);
    c.evaluation.terrains = drawTerrainSeeds(c.evaluation.terrains, static_cast<unsigned>(seeds), "terrain_seeds");
  }
  c.evaluation.aggregateMin = parseAggregate(text(o, "aggregate"), c.evaluation.terrains.size(), "aggregate");
  if (const std::string bounds = text(o, "bounds"); !bounds.empty()) c.bounds = GenotypeBounds::parse(bounds, c.bounds);
  c.protocol = app::chooseProtocol(text(o, "protocol"), std::nullopt, OptionStyle::Python);
  const std::string gaitModel = text(o, "gait_model");
  if (!GaitModels().contains(gaitModel))
    throw Error("gait_model: \"" + gaitModel + "\" is not a gait model (" + GaitModels().namesText() + ")");
  c.evaluation.gaitModel = gaitModel;
  c.evaluation.transport.loss = number(o, "loss");
  c.evaluation.transport.latencyMs = number(o, "latency_ms");
  c.evaluation.transport.driftPpm = number(o, "drift_ppm");
  c.evaluation.transport.randomPhase = flag(o, "random_phase");
  app::options::loss().check(c.evaluation.transport.loss, OptionStyle::Python);
  app::options::latencyMs().check(c.evaluation.transport.latencyMs, OptionStyle::Python);
  app::options::driftPpm().check(c.evaluation.transport.driftPpm, OptionStyle::Python);
  validateEvolutionConfig(c);
  const bool force = flag(o, "force");
  const std::string out = text(o, "out");
  std::atomic<bool> stop{false};
  ThreadEvaluator evaluator{static_cast<unsigned>(workers), nullptr};
  evaluator.stop = std::shared_ptr<std::atomic<bool>>(&stop, [](std::atomic<bool>*) {});
  std::optional<EvolutionRun> run;
  interruptible(stop, [&] {  // generation 0 is evaluated here
    run.emplace(EvolutionRun::create(out, robotFile, c, force, pagmo::bfe(evaluator)));
    return true;
  });
  auto report = [&](const GenerationRecord& r) {
    if (!progress) return;
    py::gil_scoped_acquire acquire;
    progress(generationDict(r));
  };
  report(run->log().back());  // generation 0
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
  m.def("default_bounds", &defaultBounds);
  m.def("save_genotype", &saveGenotype);
}

}  // namespace hormodular::python
