// SPDX-License-Identifier: GPL-3.0-or-later
#include "study/study_database.hpp"

#include <chrono>
#include <ctime>

namespace hormodular::study {

namespace fs = std::filesystem;

namespace {

// Schema 1. Speeds in cm/s, times in s; documented in docs/studies.md.
constexpr const char* kSchema = R"(
CREATE TABLE study (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  name TEXT NOT NULL,
  definition TEXT NOT NULL,
  created_utc TEXT NOT NULL,
  hormodular_version TEXT NOT NULL);
CREATE TABLE cells (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  robot TEXT NOT NULL,
  robot_file TEXT NOT NULL,
  gait_model TEXT NOT NULL,
  terrain TEXT NOT NULL,
  bounds TEXT NOT NULL);
CREATE TABLE runs (
  id INTEGER PRIMARY KEY,
  cell_id INTEGER NOT NULL REFERENCES cells (id),
  seed INTEGER NOT NULL,
  folder TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('pending', 'running', 'done')),
  generations_done INTEGER NOT NULL DEFAULT 0,
  evaluations INTEGER NOT NULL DEFAULT 0,
  best_cm_s REAL,
  wall_s REAL NOT NULL DEFAULT 0,
  cpu_s REAL NOT NULL DEFAULT 0,
  UNIQUE (cell_id, seed));
CREATE TABLE generations (
  run_id INTEGER NOT NULL REFERENCES runs (id),
  generation INTEGER NOT NULL,
  evaluations INTEGER NOT NULL,
  best_cm_s REAL NOT NULL,
  median_cm_s REAL,
  mean_cm_s REAL NOT NULL,
  worst_cm_s REAL NOT NULL,
  elapsed_s REAL NOT NULL,
  PRIMARY KEY (run_id, generation));
CREATE TABLE best_genotypes (
  run_id INTEGER PRIMARY KEY REFERENCES runs (id),
  genotype TEXT NOT NULL);
)";

std::string utcNow() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

void configure(Database& db) {
  db.exec("PRAGMA journal_mode = WAL");
  db.exec("PRAGMA synchronous = NORMAL");  // with WAL: durable at each checkpoint, never corrupt
  db.exec("PRAGMA foreign_keys = ON");
}

}  // namespace

StudyDatabase StudyDatabase::create(const fs::path& file, const StudyDefinition& study) {
  auto db = std::make_unique<Database>(file, Database::Mode::Create);
  configure(*db);
  Transaction transaction(*db);
  db->exec(kSchema);
  db->prepare("INSERT INTO study VALUES (1, ?, ?, ?, ?)")
      .bind(1, study.name)
      .bind(2, study.fingerprint())
      .bind(3, utcNow())
      .bind(4, std::string(HORMODULAR_VERSION))
      .run();
  Statement cell =
      db->prepare("INSERT INTO cells (name, robot, robot_file, gait_model, terrain, bounds) VALUES (?, ?, ?, ?, ?, ?)");
  Statement run = db->prepare("INSERT INTO runs (cell_id, seed, folder, status) VALUES (?, ?, ?, 'pending')");
  for (const auto& c : study.cells) {
    if (c.bodies) {  // its robot is the cell's name, its robot file none: its bodies are evolved
      const StudyBodyCell& bodies = study.bodyCells[*c.bodies];
      cell.bind(1, c.name).bind(2, bodies.name).bind(3, std::string()).bind(4, c.gaitModel).bind(5, c.terrain);
      cell.bind(6, bodies.config.bounds.toString()).run();
      continue;
    }
    const StudyRobot& robot = study.robots[c.robot];
    cell.bind(1, c.name).bind(2, robot.name).bind(3, robot.given).bind(4, c.gaitModel).bind(5, c.terrain);
    cell.bind(6, study.configFor(c, study.seeds.front()).bounds.toString()).run();
  }
  for (const auto& r : study.runs())  // cells got ids 1, 2, … in their order
    run.bind(1, static_cast<std::int64_t>(r.cell + 1))
        .bind(2, static_cast<std::int64_t>(r.seed))
        .bind(3, "runs/" + study.cells[r.cell].name + "/" + std::to_string(r.seed))
        .run();
  db->exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
  transaction.commit();
  return StudyDatabase(std::move(db));
}

StudyDatabase StudyDatabase::open(const fs::path& file, bool writable) {
  if (!fs::is_regular_file(file)) throw Error({file.string(), 0}, "no study database here");
  auto db = std::make_unique<Database>(file, writable ? Database::Mode::ReadWrite : Database::Mode::ReadOnly);
  int version = 0;
  try {
    Statement v = db->prepare("PRAGMA user_version");
    if (v.step()) version = static_cast<int>(v.integer(0));
  } catch (const Error&) {
    throw Error({file.string(), 0}, "not an SQLite database (a study's study.sqlite)");
  }
  if (version > kSchemaVersion)
    throw Error({file.string(), 0}, "made by a newer hormodular (study schema " + std::to_string(version) +
                                        "; this build reads schema " + std::to_string(kSchemaVersion) + " and older)");
  bool hasStudy = false;
  {
    Statement tables = db->prepare("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'study'");
    hasStudy = tables.step() && tables.integer(0) == 1;
  }
  if (version < 1 || !hasStudy) throw Error({file.string(), 0}, "not a hormodular study database");
  if (writable) configure(*db);
  return StudyDatabase(std::move(db));
}

std::string StudyDatabase::name() {
  Statement s = db_->prepare("SELECT name FROM study");
  return s.step() ? s.text(0) : "";
}

std::string StudyDatabase::fingerprint() {
  Statement s = db_->prepare("SELECT definition FROM study");
  return s.step() ? s.text(0) : "";
}

std::vector<RunRow> StudyDatabase::runs() {
  std::vector<RunRow> out;
  Statement s = db_->prepare(
      "SELECT runs.id, cells.name, runs.seed, runs.folder, runs.status, runs.cpu_s FROM runs JOIN cells ON "
      "cells.id = runs.cell_id ORDER BY runs.id");
  while (s.step())
    out.push_back({s.integer(0), s.text(1), static_cast<unsigned>(s.integer(2)), s.text(3), s.text(4), s.real(5)});
  return out;
}

void StudyDatabase::markRunning(std::int64_t run) {
  db_->prepare("UPDATE runs SET status = 'running' WHERE id = ? AND status = 'pending'").bind(1, run).run();
}

void StudyDatabase::recordGeneration(std::int64_t run, const GenerationRecord& r, double cpuSeconds) {
  Transaction transaction(*db_);
  db_->prepare("INSERT OR REPLACE INTO generations VALUES (?, ?, ?, ?, ?, ?, ?, ?)")
      .bind(1, run)
      .bind(2, static_cast<std::int64_t>(r.generation))
      .bind(3, static_cast<std::int64_t>(r.evaluations))
      .bind(4, r.best)
      .bind(5, r.median)
      .bind(6, r.mean)
      .bind(7, r.worst)
      .bind(8, r.elapsed)
      .run();
  // The best so far is the best of every generation: DE keeps its champion.
  db_->prepare(
         "UPDATE runs SET status = 'running', generations_done = ?, evaluations = ?, best_cm_s = (SELECT "
         "max(best_cm_s) "
         "FROM generations WHERE run_id = ?), wall_s = ?, cpu_s = ? WHERE id = ?")
      .bind(1, static_cast<std::int64_t>(r.generation))
      .bind(2, static_cast<std::int64_t>(r.evaluations))
      .bind(3, run)
      .bind(4, r.elapsed)
      .bind(5, cpuSeconds)
      .bind(6, run)
      .run();
  transaction.commit();
}

void StudyDatabase::finishRun(std::int64_t run, const std::string& genotype, double bestCmS, double cpuSeconds) {
  Transaction transaction(*db_);
  db_->prepare("INSERT OR REPLACE INTO best_genotypes VALUES (?, ?)").bind(1, run).bind(2, genotype).run();
  db_->prepare("UPDATE runs SET status = 'done', best_cm_s = ?, cpu_s = ? WHERE id = ?")
      .bind(1, bestCmS)
      .bind(2, cpuSeconds)
      .bind(3, run)
      .run();
  transaction.commit();
}

}  // namespace hormodular::study
