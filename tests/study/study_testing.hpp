// SPDX-License-Identifier: GPL-3.0-or-later
// What two studies are compared by: every table of the database and every file of the study folder,
// all but the times (the only thing two runs of one study may differ in).
#pragma once

#include <sqlite3.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "cli/cli_runner.hpp"

namespace hormodular::testing {

// The columns that hold times (created_utc, wall_s, cpu_s, elapsed_s): left out.
inline bool isTimeColumn(const std::string& column) {
  static const std::set<std::string> times = {"created_utc", "wall_s", "cpu_s", "elapsed_s"};
  return times.count(column) > 0;
}

// Every table of `database` (its schema and user_version too), row by row, each value exactly (a
// REAL to 17 digits), the time columns left out; "" when it cannot be opened.
inline std::string studyTablesOf(const std::filesystem::path& database) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(database.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    return "";
  }
  std::ostringstream out;
  auto each = [&](const std::string& sql, const std::function<void(sqlite3_stmt*)>& row) {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) {
      out << "cannot run " << sql << ": " << sqlite3_errmsg(db) << "\n";
      return;
    }
    while (sqlite3_step(s) == SQLITE_ROW) row(s);
    sqlite3_finalize(s);
  };
  each("PRAGMA user_version", [&](sqlite3_stmt* s) { out << "user_version " << sqlite3_column_int(s, 0) << "\n"; });
  std::vector<std::string> tables;
  each("SELECT name, sql FROM sqlite_master ORDER BY name", [&](sqlite3_stmt* s) {
    const auto* name = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
    const auto* sql = reinterpret_cast<const char*>(sqlite3_column_text(s, 1));
    out << "schema " << name << ": " << (sql ? sql : "") << "\n";
    if (sql && std::string(sql).starts_with("CREATE TABLE")) tables.push_back(name);
  });
  for (const auto& table : tables) {
    out << "table " << table << "\n";
    each("SELECT * FROM " + table + " ORDER BY 1, 2", [&](sqlite3_stmt* s) {
      for (int i = 0; i < sqlite3_column_count(s); ++i) {
        const std::string column = sqlite3_column_name(s, i);
        if (isTimeColumn(column)) continue;
        out << column << "=";
        switch (sqlite3_column_type(s, i)) {
          case SQLITE_NULL:
            out << "NULL";
            break;
          case SQLITE_INTEGER:
            out << sqlite3_column_int64(s, i);
            break;
          case SQLITE_FLOAT: {
            char text[40];
            std::snprintf(text, sizeof text, "%.17g", sqlite3_column_double(s, i));
            out << text;
            break;
          }
          default:
            out << '"' << reinterpret_cast<const char*>(sqlite3_column_text(s, i)) << '"';
        }
        out << " ";
      }
      out << "\n";
    });
  }
  sqlite3_close(db);
  return out.str();
}

// Every file under `folder` by its path, with its content: log.csv without its last column (the
// wall time), summary.json without wall_time_s; checkpoint.bin (which holds the wall time) and the
// lock file (a PID) by name only; the database by its tables (tablesOf), its write-ahead log and
// shared memory (SQLite's own) left out.
inline std::map<std::string, std::string> studyFilesOf(const std::filesystem::path& folder) {
  namespace fs = std::filesystem;
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    const std::string path = fs::relative(entry.path(), folder).string();
    if (entry.is_directory()) {
      files[path + "/"] = "";
      continue;
    }
    if (name == "study.sqlite-wal" || name == "study.sqlite-shm") continue;
    std::string content = readAll(entry.path());
    if (name == "study.sqlite") {
      content = studyTablesOf(entry.path());
    } else if (name == "checkpoint.bin" || name == ".hormodular.lock") {
      content = "";
    } else if (name == "log.csv") {
      std::string out, line;
      std::istringstream in(content);
      while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
      content = out;
    } else if (name == "summary.json") {
      auto j = nlohmann::json::parse(content);
      j.erase("wall_time_s");
      content = j.dump(2);
    }
    files[path] = content;
  }
  return files;
}

}  // namespace hormodular::testing
