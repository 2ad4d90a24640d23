// SPDX-License-Identifier: GPL-3.0-or-later
// DIR/study.sqlite (docs/studies.md, "The database"): the study, its cells, its runs, every
// generation of every run and every run's best genotype. One writer (the study runner, holding the
// folder's lock), one transaction per generation, write-ahead log: a kill at any moment leaves a
// database that passes PRAGMA integrity_check and resumes.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "hormodular/evolve/evolution.hpp"
#include "sqlite/sqlite.hpp"
#include "study/study_definition.hpp"
#include "study/study_schema.hpp"

namespace hormodular::study {

using sqlite::Database;
using sqlite::Statement;
using sqlite::Transaction;

struct RunRow {
  std::int64_t id = 0;
  std::string cell;
  unsigned seed = 0;
  std::string folder;  // relative to the study folder
  std::string status;  // pending, running, done
  double cpuSeconds = 0;
};

class StudyDatabase {
 public:
  // A new database holding `study`: its cells and every run, pending.
  static StudyDatabase create(const std::filesystem::path& file, const StudyDefinition& study);
  // An existing one; an Error naming the file when it is not a study database or is newer.
  static StudyDatabase open(const std::filesystem::path& file, bool writable);

  std::string name();
  std::string fingerprint();
  std::vector<RunRow> runs();  // in the order they run: cell by cell, seed by seed

  void markRunning(std::int64_t run);
  // One generation, in one transaction with the run's progress (generations, evaluations, best,
  // wall and CPU time). A generation already there (a resumed run) is replaced by the same values.
  void recordGeneration(std::int64_t run, const GenerationRecord& record, double cpuSeconds);
  // `bestCmS`: the run's champion, the best ever evaluated.
  void finishRun(std::int64_t run, const std::string& genotype, double bestCmS, double cpuSeconds);

  Database& database() { return *db_; }

 private:
  explicit StudyDatabase(std::unique_ptr<Database> db) : db_(std::move(db)) {}
  std::unique_ptr<Database> db_;
};

}  // namespace hormodular::study
