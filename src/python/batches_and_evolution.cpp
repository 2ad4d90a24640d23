// SPDX-License-Identifier: GPL-3.0-or-later
// Batches of genotypes evaluated in parallel (evaluate), evolution into a run folder (evolve), and
// the genotypes' bounds and files.
#include <algorithm>
#include <filesystem>

#include "evolve_request/evolve_request.hpp"
#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/gait/gait_model.hpp"
#include "hormodular/hormones/protocols.hpp"
#include "python/core.hpp"

namespace hormodular::python {
namespace {

using GenesArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// The genotypes of one robot's group of a batch: the rows of an N × D array, or a 1-D array's one
// genotype; errors name `where` ("genotypes row 3", "pairs[2]").
std::vector<Genotype> genotypeRows(const GenesArray& genotypes, int modules, const GaitModel& model,
                                   const std::string& where) {
  if (genotypes.ndim() != 1 && genotypes.ndim() != 2)
    throw py::value_error(where + ": expected an N × D array (one genotype per row)");
  const bool rows = genotypes.ndim() == 2;
  const auto count = rows ? static_cast<size_t>(genotypes.shape(0)) : 1;
  const auto columns = static_cast<size_t>(genotypes.shape(rows ? 1 : 0));
  const double* data = genotypes.data();
  std::vector<Genotype> batch;
  for (size_t r = 0; r < count; ++r)
    batch.push_back(genotypeFromGenes(std::vector<double>(data + r * columns, data + (r + 1) * columns), modules,
                                      rows ? where + " row " + std::to_string(r) : where, model));
  return batch;
}

Protocol protocolNamed(const std::string& name) {
  if (const auto protocol = parseProtocol(name)) return *protocol;
  throw Error("protocol: \"" + name + "\" is not a protocol (" + protocolNamesText() + ")");
}

// Speeds in cm/s of a batch in groups of one robot each: (robot, genotypes, what errors call them).
// A closed-loop gait model runs every genotype through the hormone controller, keyed by `protocol`
// as evolve keys its candidates; the sinusoid runs them open loop.
py::array_t<double> evaluate(const std::vector<std::tuple<RobotHandlePtr, GenesArray, std::string>>& groups,
                             double evaluationTime, py::handle workersValue, py::handle settingsValue,
                             const std::string& gaitModelName, const std::string& protocolName) {
  checkNumber(evaluationTime, evaluationTimeRule(), {}, "eval_time");
  const int workers = wholeNumber(workersValue, "workers", 1, 1024);
  const GaitModelPtr model = genotypeGaitModel(gaitModelName);
  const Protocol protocol = protocolNamed(protocolName);
  EvaluationSetup evaluation;
  evaluation.gaitModel = gaitModelName;
  const bool closedLoop = evaluation.closedLoop();  // as evolve decides it on the ideal transport
  const SimulationSettings settings = settingsOf(settingsValue);
  std::vector<GaitCandidate> batch;
  for (const auto& [robot, genotypes, where] : groups) {
    const std::vector<Genotype> rows = genotypeRows(genotypes, robot->robot->moduleCount(), *model, where);
    const auto pool = robot->pool(settings);  // built once per robot, kept for its next call
    for (size_t r = 0; r < rows.size(); ++r) {
      if (!closedLoop) {
        batch.push_back({pool, rows[r], std::nullopt, robot->robot});
        continue;
      }
      try {
        batch.push_back(keyedCandidate(pool, robot->robot, rows[r], model, protocol));
      } catch (const Error& e) {
        throw Error((genotypes.ndim() == 2 ? where + " row " + std::to_string(r) : where) + ": " + e.what());
      }
    }
  }
  std::atomic<bool> stop{false};
  const std::vector<double> speeds = interruptible(
      stop, [&] { return evaluateCandidates(batch, evaluationTime, static_cast<unsigned>(workers), &stop); });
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

// Several objectives: front.csv's members as dicts (member, each objective's score, gaits: the folder).
py::list frontOf(const EvolutionRun& run) {
  py::list front;
  const auto& objectives = run.config().evaluation.objectives;
  const auto scores = run.populationScores();
  const auto members = run.front();
  for (std::size_t k = 0; k < members.size(); ++k) {
    py::dict member;
    member["member"] = k + 1;
    for (std::size_t o = 0; o < objectives.size(); ++o)
      member[py::str(fitnessSpec(objectives[o]))] = scores[members[k]][o];
    member["gaits"] = (run.folder() / "front" / std::to_string(k + 1)).string();
    front.append(member);
  }
  return front;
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
  r.objectives = text(o, "objectives");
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
  result["best_speed_cm_s"] = run->bestShownScore();  // the fitness's (first objective's) score as shown
  result["generations"] = run->generation();
  result["evaluations"] = run->log().back().evaluations;
  result["best_genotype"] = formatGenotype(run->best());
  result["files"] = run->outputs();  // what the folder holds, as `hormodular evolve` lists it
  py::list log;
  for (const auto& r : run->log()) log.append(generationDict(r));
  result["log"] = log;
  if (!run->config().evaluation.objectives.empty()) {
    result["front"] = frontOf(*run);
    result["hypervolume"] = run->log().back().hypervolume;
  }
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
