// SPDX-License-Identifier: GPL-3.0-or-later
// Runs a study (hormodular study STUDY.json -o DIR): every run of every cell as `evolve` runs it (a
// body cell's as `evolve-body` does), into DIR/runs/CELL/SEED/, recorded in DIR/study.sqlite
// generation by generation (a body run's batch by batch).
#pragma once

#include <atomic>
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
  GenerationRecord generation;     // its last generation (of a body run: its last batch)
  unsigned generations = 0;        // of the run (of a body run: its last batch's number)
  int bodiesDone = 0, bodies = 0;  // a body run's bodies evaluated and in all (0 for a robot's run)
  double etaSeconds = -1;          // -1 while unknown
  bool runFinished = false;
};

struct StudyRunOptions {
  bool resume = false;       // continue the study in the folder (its definition must be the same)
  unsigned bodyWorkers = 1;  // threads of a body cell's run (each body's inner search on one)
  // When it turns true, a body run ends after the bodies being evaluated (kept) and the study stops
  // with an Error, ready for resume (a robot run stops by its evaluator's own flag).
  const std::atomic<bool>* stop = nullptr;
  std::function<void(const StudyProgress&)> progress;
  std::function<void(const std::string&)> note;  // "resuming …", "skipping …"
  std::function<void()> started;                 // the folder is the study's and locked: runs begin
};

// Makes the study folder (new or empty; with `resume`, one holding this study), locks it for the
// whole run, and runs what is left: a run marked done is not run again, one in progress resumes
// from its checkpoint. Refusals come before anything is written.
// `evaluatorFor(i)` gives the evaluator of run i of study.runs() (threads: the same for all; MPI:
// one naming the run's problem); a body cell's run is not given one: it runs on bodyWorkers threads.
void runStudy(const StudyDefinition& study, const std::filesystem::path& folder,
              const std::function<pagmo::bfe(std::size_t run)>& evaluatorFor, const StudyRunOptions& options);
// The same evaluator for every run.
void runStudy(const StudyDefinition& study, const std::filesystem::path& folder, const pagmo::bfe& evaluator,
              const StudyRunOptions& options);

}  // namespace hormodular::study
