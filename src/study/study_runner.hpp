// SPDX-License-Identifier: GPL-3.0-or-later
// Runs a study (hormodular study STUDY.json -o DIR): every run of every cell as `evolve` runs it,
// into DIR/runs/CELL/SEED/, recorded in DIR/study.sqlite generation by generation.
#pragma once

#include <filesystem>
#include <functional>
#include <pagmo/bfe.hpp>
#include <string>

#include "hormodular/evolve/evolution.hpp"
#include "study/study_definition.hpp"

namespace hormodular::study {

struct StudyProgress {
  std::size_t cellsDone = 0, cells = 0;
  std::size_t runsDone = 0, runs = 0;
  std::string cell;  // the run in progress
  unsigned seed = 0;
  GenerationRecord generation;  // its last generation
  unsigned generations = 0;     // of each run
  double etaSeconds = -1;       // -1 while unknown
  bool runFinished = false;
};

struct StudyRunOptions {
  bool resume = false;  // continue the study in the folder (its definition must be the same)
  std::function<void(const StudyProgress&)> progress;
  std::function<void(const std::string&)> note;  // "resuming …", "skipping …"
  std::function<void()> started;                 // the folder is the study's and locked: runs begin
};

// Makes the study folder (new or empty; with `resume`, one holding this study), locks it for the
// whole run, and runs what is left: a run marked done is not run again, one in progress resumes
// from its checkpoint. Refusals come before anything is written.
// `evaluatorFor(i)` gives the evaluator of run i of study.runs() (threads: the same for all; MPI:
// one naming the run's problem).
void runStudy(const StudyDefinition& study, const std::filesystem::path& folder,
              const std::function<pagmo::bfe(std::size_t run)>& evaluatorFor, const StudyRunOptions& options);
// The same evaluator for every run.
void runStudy(const StudyDefinition& study, const std::filesystem::path& folder, const pagmo::bfe& evaluator,
              const StudyRunOptions& options);

}  // namespace hormodular::study
