// SPDX-License-Identifier: GPL-3.0-or-later
#include "python/study_bindings.hpp"

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <thread>

#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/gait/genotype.hpp"
#include "hormodular/numbers.hpp"
#include "python/core.hpp"
#include "study/study_definition.hpp"
#include "study/study_runner.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace hormodular::python {

namespace {

// A genotype's genes in a genotype file's order: per module A O Phi and the gait model's columns, then f.
py::array_t<double> genesOf(const Genotype& genotype) {
  std::vector<double> genes;
  for (const auto& p : genotype.modules) {
    genes.insert(genes.end(), {p.amplitude, p.offset, p.phase});
    genes.insert(genes.end(), p.extra.begin(), p.extra.end());
  }
  genes.push_back(genotype.frequency);
  return py::array_t<double>(static_cast<py::ssize_t>(genes.size()), genes.data());
}

py::dict progressDict(const study::StudyProgress& p) {
  const GenerationRecord& g = p.generation;
  return py::dict("cells_done"_a = p.cellsDone, "cells"_a = p.cells, "runs_done"_a = p.runsDone, "runs"_a = p.runs,
                  "cell"_a = p.cell, "seed"_a = p.seed, "generation"_a = g.generation, "generations"_a = p.generations,
                  "evaluations"_a = g.evaluations, "best_cm_s"_a = g.best, "median_cm_s"_a = g.median,
                  "mean_cm_s"_a = g.mean, "worst_cm_s"_a = g.worst, "elapsed_s"_a = g.elapsed,
                  "eta_s"_a = p.etaSeconds < 0 ? py::object(py::none()) : py::float_(p.etaSeconds),
                  "run_finished"_a = p.runFinished, "bodies_done"_a = p.bodiesDone, "bodies"_a = p.bodies);
}

// hormodular study FILE -o OUT [--resume] [--workers N], with the CLI's checks and refusals;
// `progress(record)` and `note(text)` are called with the GIL, from the thread that runs the study.
void runStudy(const std::string& file, const std::string& out, bool resume, std::optional<double> workers,
              const py::object& progress, const py::object& note, const InterruptibleRunner& runInterruptibly) {
  if (out.empty()) throw Error("out: the study folder is missing");
  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  if (workers) {
    checkNumber(*workers, NumberRule::wholeBetween(1, 1024), {}, "workers");
    threads = static_cast<unsigned>(*workers);
  }
  const study::StudyDefinition definition = study::readStudyFile(file);
  std::atomic<bool> stop{false};
  study::StudyRunOptions options;
  options.resume = resume;
  options.bodyWorkers = threads;
  options.stop = &stop;
  if (!progress.is_none())
    options.progress = [&](const study::StudyProgress& p) {
      py::gil_scoped_acquire acquire;
      progress(progressDict(p));
    };
  if (!note.is_none())
    options.note = [&](const std::string& text) {
      py::gil_scoped_acquire acquire;
      note(text);
    };
  // Ctrl-C: no evaluation starts after it; the run in progress resumes from its last checkpoint.
  const pagmo::bfe evaluator(ThreadEvaluator{threads, std::shared_ptr<std::atomic<bool>>(&stop, [](auto*) {})});
  runInterruptibly(stop, [&] { study::runStudy(definition, out, evaluator, options); });
}

}  // namespace

void bindStudy(py::module_& m, InterruptibleRunner runInterruptibly) {
  m.def(
      "run_study",
      [runInterruptibly](const std::string& file, const std::string& out, bool resume, std::optional<double> workers,
                         const py::object& progress, const py::object& note) {
        runStudy(file, out, resume, workers, progress, note, runInterruptibly);
      },
      "file"_a, "out"_a, "resume"_a, "workers"_a, "progress"_a, "note"_a);
  // A genotype file as genes, checked as `hormodular simulate --open-loop --params` checks it;
  // returns (genes, warnings).
  m.def(
      "load_genotype",
      [](const std::string& path, const std::string& gaitModel) {
        Diagnostics notes;
        const Genotype genotype = readGenotype(path, -1, &notes, true, std::nullopt, *genotypeGaitModel(gaitModel));
        std::vector<std::string> warnings;
        for (const auto& n : notes) warnings.push_back(n.format());
        return py::make_tuple(genesOf(genotype), warnings);
      },
      "path"_a, "gait_model"_a);
}

}  // namespace hormodular::python
