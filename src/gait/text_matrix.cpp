// SPDX-License-Identifier: GPL-3.0-or-later
#include "gait/text_matrix.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "hormodular/error.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular {

namespace {
std::vector<std::string> lowerWords(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) {
    for (char& c : w) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    words.push_back(w);
  }
  return words;
}

// A header that names its columns ("# Created by hormodular. Columns: ID A O Phi") names the
// columns they are read as: a table whose header says "ID O A Phi", or has a K column where the
// model has none, would be read silently as another table.
void checkNamedColumns(const std::string& line, const std::string& fileName, int lineNumber,
                       const std::string& columnNames) {
  const std::string marker = "Columns:";
  const size_t at = line.find(marker);
  if (at == std::string::npos) return;
  const std::string expected = columnNames.substr(0, columnNames.find(':'));
  if (lowerWords(line.substr(at + marker.size())) != lowerWords(expected))
    throw Error({fileName, lineNumber}, "the header names the columns" + line.substr(at + marker.size()) +
                                            "; they are read as " + expected + " (" + columnNames +
                                            "): fix the header or the table");
}
}  // namespace

std::vector<TextMatrixRow> parseTextMatrix(const std::string& text, const std::string& fileName, size_t columns,
                                           const std::string& columnNames) {
  std::vector<TextMatrixRow> rows;
  std::istringstream in(text);
  std::string line;
  int lineNumber = 0;
  long declaredRows = -1;
  int declaredRowsLine = 0;
  while (std::getline(in, line)) {
    ++lineNumber;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    if (line[first] == '#' || line[first] == '%') {
      checkNamedColumns(line, fileName, lineNumber, columnNames);
      std::istringstream header(line.substr(first + 1));
      std::string key;
      long value = 0;
      if (header >> key && (header >> value)) {
        if (key == "columns:" && value != static_cast<long>(columns))
          throw Error({fileName, lineNumber}, "the header declares " + std::to_string(value) +
                                                  " columns; this table has " + std::to_string(columns) + " (" +
                                                  columnNames + ")");
        if (key == "rows:") {
          declaredRows = value;
          declaredRowsLine = lineNumber;
        }
      }
      continue;
    }
    TextMatrixRow row;
    row.line = lineNumber;
    std::istringstream fields(line);
    std::string token;
    while (fields >> token) {
      const auto value = parseNumber(token);
      if (!value)
        throw Error({fileName, lineNumber},
                    "\"" + token + "\" is not a number (column " + std::to_string(row.values.size() + 1) + ")");
      row.values.push_back(*value);
    }
    if (row.values.size() != columns)
      throw Error({fileName, lineNumber}, "expected " + std::to_string(columns) + " columns (" + columnNames +
                                              "), found " + std::to_string(row.values.size()));
    rows.push_back(std::move(row));
  }
  if (declaredRows >= 0 && declaredRows != static_cast<long>(rows.size()))
    throw Error({fileName, declaredRowsLine}, "the header declares " + std::to_string(declaredRows) +
                                                  " rows but the table has " + std::to_string(rows.size()));
  return rows;
}

std::string formatTextMatrix(const std::string& name, const std::vector<std::vector<double>>& rows, size_t columns,
                             const std::string& columnNames) {
  std::ostringstream out;
  out << "# Created by hormodular. Columns: " << columnNames << "\n"
      << "# name: " << name << "\n# type: matrix\n# rows: " << rows.size() << "\n# columns: " << columns << "\n";
  for (const auto& row : rows) {
    for (double v : row) {
      // Keys are whole numbers up to 2^48: print them as such, never as "1e+14".
      const bool whole = v == std::floor(v) && std::abs(v) < 0x1p53 && !(v == 0 && std::signbit(v));
      out << ' ' << (whole ? std::to_string(static_cast<long long>(v)) : formatNumber(v));
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace hormodular
