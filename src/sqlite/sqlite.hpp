// SPDX-License-Identifier: GPL-3.0-or-later
// A thin RAII layer over SQLite's C API: a connection, prepared statements, a transaction. Every
// failure is an Error naming the database file and SQLite's reason.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

struct sqlite3;
struct sqlite3_stmt;

namespace hormodular::sqlite {

class Statement;

class Database {
 public:
  enum class Mode { ReadOnly, ReadWrite, Create };
  Database(const std::filesystem::path& file, Mode mode);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void exec(const std::string& sql);
  Statement prepare(const std::string& sql);
  std::int64_t lastInsertId() const;
  [[noreturn]] void fail(const std::string& what) const;
  const std::filesystem::path& file() const { return file_; }
  sqlite3* handle() { return db_; }

 private:
  std::filesystem::path file_;
  sqlite3* db_ = nullptr;
};

class Statement {
 public:
  Statement(Database& db, sqlite3_stmt* statement) : db_(&db), statement_(statement) {}
  ~Statement();
  Statement(Statement&& other) noexcept : db_(other.db_), statement_(other.statement_) { other.statement_ = nullptr; }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int index, double value);
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, const std::string& value);
  Statement& bindNull(int index);
  // Steps once: true while a row is there to read.
  bool step();
  // Runs a statement that returns no rows, then makes it ready to run again.
  void run();
  void reset();

  std::int64_t integer(int column) const;
  double real(int column) const;  // NaN for NULL
  std::string text(int column) const;
  bool isNull(int column) const;

 private:
  Database* db_;
  sqlite3_stmt* statement_;
};

// BEGIN IMMEDIATE … COMMIT; rolled back when left by an exception.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  void commit();

 private:
  Database& db_;
  bool done_ = false;
};

}  // namespace hormodular::sqlite
