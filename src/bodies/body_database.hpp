// SPDX-License-Identifier: GPL-3.0-or-later
// bodies.sqlite: every body a body-evolution run evaluated, its lineage and its result, and the
// run's log (docs/bodies.md has the schema). Written one body per transaction, so a killed run
// loses at most the bodies being evaluated.
#pragma once

#include <filesystem>
#include <mutex>
#include <vector>

#include "bodies/body_evolution.hpp"
#include "sqlite/sqlite.hpp"

namespace hormodular::bodies {

inline constexpr const char* kBodiesDatabase = "bodies.sqlite";

class BodyDatabase {
 public:
  enum class Mode { ReadOnly, Create, Continue };
  BodyDatabase(const std::filesystem::path& file, Mode mode);

  void add(const BodyRecord& body);
  void addBatch(const BatchRecord& batch);
  // The MAP-Elites archive after the last batch: cell (x, y) → body.
  struct Cell {
    int x = 0, y = 0, body = 0;
  };
  void replaceArchive(const std::vector<Cell>& cells);
  std::vector<Cell> archive();

  std::vector<BodyRecord> bodies();  // by id
  std::vector<BatchRecord> batches();

 private:
  std::mutex mutex_;
  sqlite::Database db_;
};

}  // namespace hormodular::bodies
