// SPDX-License-Identifier: GPL-3.0-or-later
#include "bodies/body_database.hpp"

#include <cmath>

#include "hormodular/error.hpp"
#include "util/kill_point.hpp"

namespace hormodular::bodies {

namespace {

constexpr int kBodySchemaVersion = 1;

constexpr const char* kSchema = R"(
CREATE TABLE bodies (
  id INTEGER PRIMARY KEY,
  batch INTEGER NOT NULL,
  operation TEXT NOT NULL,
  parent INTEGER REFERENCES bodies(id),
  other_parent INTEGER REFERENCES bodies(id),
  robot_xml TEXT NOT NULL,
  modules INTEGER NOT NULL,
  limbs INTEGER NOT NULL,
  depth INTEGER NOT NULL,
  ok INTEGER NOT NULL,
  failure TEXT NOT NULL,
  score REAL,
  evaluations INTEGER NOT NULL,
  signature TEXT NOT NULL,
  gait TEXT NOT NULL,
  seconds REAL NOT NULL,
  build_seconds REAL NOT NULL
);
CREATE TABLE batches (
  batch INTEGER PRIMARY KEY,
  bodies INTEGER NOT NULL,
  best REAL NOT NULL,
  mean REAL NOT NULL,
  coverage INTEGER NOT NULL,
  qd_score REAL NOT NULL,
  elapsed REAL NOT NULL
);
CREATE TABLE archive (
  x INTEGER NOT NULL,
  y INTEGER NOT NULL,
  body INTEGER NOT NULL REFERENCES bodies(id),
  PRIMARY KEY (x, y)
);
)";

sqlite::Database::Mode databaseMode(BodyDatabase::Mode mode) {
  switch (mode) {
    case BodyDatabase::Mode::ReadOnly:
      return sqlite::Database::Mode::ReadOnly;
    case BodyDatabase::Mode::Create:
      return sqlite::Database::Mode::Create;
    case BodyDatabase::Mode::Continue:
      return sqlite::Database::Mode::ReadWrite;
  }
  return sqlite::Database::Mode::ReadOnly;
}

void bindOptional(sqlite::Statement& s, int index, const std::optional<int>& value) {
  if (value)
    s.bind(index, static_cast<std::int64_t>(*value));
  else
    s.bindNull(index);
}

}  // namespace

BodyDatabase::BodyDatabase(const std::filesystem::path& file, Mode mode) : db_(file, databaseMode(mode)) {
  if (mode == Mode::Create) {
    sqlite::Transaction transaction(db_);
    db_.exec(kSchema);
    db_.exec("PRAGMA user_version = " + std::to_string(kBodySchemaVersion));
    transaction.commit();
    return;
  }
  auto version = db_.prepare("PRAGMA user_version");
  if (!version.step() || version.integer(0) != kBodySchemaVersion)
    throw Error({file.string(), 0},
                "not a body-evolution database of this version (schema " + std::to_string(kBodySchemaVersion) + ")");
}

void BodyDatabase::add(const BodyRecord& b) {
  std::lock_guard lock(mutex_);
  sqlite::Transaction transaction(db_);
  auto s = db_.prepare(
      "INSERT INTO bodies (id, batch, operation, parent, other_parent, robot_xml, modules, limbs, depth, ok, "
      "failure, score, evaluations, signature, gait, seconds, build_seconds) VALUES "
      "(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17)");
  s.bind(1, std::int64_t{b.id}).bind(2, std::int64_t{b.batch}).bind(3, b.operation);
  bindOptional(s, 4, b.parent);
  bindOptional(s, 5, b.otherParent);
  s.bind(6, b.robotXml).bind(7, std::int64_t{b.modules}).bind(8, std::int64_t{b.limbs}).bind(9, std::int64_t{b.depth});
  s.bind(10, std::int64_t{b.ok ? 1 : 0}).bind(11, b.failure);
  if (std::isfinite(b.score))
    s.bind(12, b.score);
  else
    s.bindNull(12);
  s.bind(13, static_cast<std::int64_t>(b.evaluations)).bind(14, b.signature).bind(15, b.gait.dump());
  s.bind(16, b.seconds).bind(17, b.buildSeconds);
  s.run();
  killPointForTests();
  transaction.commit();
}

void BodyDatabase::addBatch(const BatchRecord& r) {
  std::lock_guard lock(mutex_);
  sqlite::Transaction transaction(db_);
  db_.prepare("INSERT OR REPLACE INTO batches VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)")
      .bind(1, std::int64_t{r.batch})
      .bind(2, std::int64_t{r.bodies})
      .bind(3, r.best)
      .bind(4, r.mean)
      .bind(5, std::int64_t{r.coverage})
      .bind(6, r.qdScore)
      .bind(7, r.elapsed)
      .run();
  transaction.commit();
}

void BodyDatabase::replaceArchive(const std::vector<Cell>& cells) {
  std::lock_guard lock(mutex_);
  sqlite::Transaction transaction(db_);
  db_.exec("DELETE FROM archive");
  auto s = db_.prepare("INSERT INTO archive VALUES (?1, ?2, ?3)");
  for (const Cell& c : cells) {
    s.bind(1, std::int64_t{c.x}).bind(2, std::int64_t{c.y}).bind(3, std::int64_t{c.body});
    s.run();
  }
  transaction.commit();
}

std::vector<BodyDatabase::Cell> BodyDatabase::archive() {
  std::lock_guard lock(mutex_);
  std::vector<Cell> cells;
  auto s = db_.prepare("SELECT x, y, body FROM archive ORDER BY x, y");
  while (s.step())
    cells.push_back({static_cast<int>(s.integer(0)), static_cast<int>(s.integer(1)), static_cast<int>(s.integer(2))});
  return cells;
}

std::vector<BodyRecord> BodyDatabase::bodies() {
  std::lock_guard lock(mutex_);
  std::vector<BodyRecord> out;
  auto s = db_.prepare(
      "SELECT id, batch, operation, parent, other_parent, robot_xml, modules, limbs, depth, ok, failure, score, "
      "evaluations, signature, gait, seconds, build_seconds FROM bodies ORDER BY id");
  const auto optionalInt = [&s](int column) {
    return s.isNull(column) ? std::nullopt : std::optional<int>(static_cast<int>(s.integer(column)));
  };
  while (s.step()) {
    BodyRecord b;
    b.id = static_cast<int>(s.integer(0));
    b.batch = static_cast<int>(s.integer(1));
    b.operation = s.text(2);
    b.parent = optionalInt(3);
    b.otherParent = optionalInt(4);
    b.robotXml = s.text(5);
    b.modules = static_cast<int>(s.integer(6));
    b.limbs = static_cast<int>(s.integer(7));
    b.depth = static_cast<int>(s.integer(8));
    b.ok = s.integer(9) != 0;
    b.failure = s.text(10);
    b.score = s.real(11);
    b.evaluations = static_cast<unsigned long>(s.integer(12));
    b.signature = s.text(13);
    try {
      b.gait = nlohmann::json::parse(s.text(14));
    } catch (const nlohmann::json::exception&) {
      throw Error({db_.file().string(), 0}, "body " + std::to_string(b.id) + "'s gait is not JSON");
    }
    b.seconds = s.real(15);
    b.buildSeconds = s.real(16);
    out.push_back(std::move(b));
  }
  return out;
}

std::vector<BatchRecord> BodyDatabase::batches() {
  std::lock_guard lock(mutex_);
  std::vector<BatchRecord> out;
  auto s = db_.prepare("SELECT batch, bodies, best, mean, coverage, qd_score, elapsed FROM batches ORDER BY batch");
  while (s.step())
    out.push_back({static_cast<int>(s.integer(0)), static_cast<int>(s.integer(1)), s.real(2), s.real(3),
                   static_cast<int>(s.integer(4)), s.real(5), s.real(6)});
  return out;
}

}  // namespace hormodular::bodies
