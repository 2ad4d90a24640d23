// SPDX-License-Identifier: GPL-3.0-or-later
// The Octave/Matlab text matrix format (`save -text`): '#' header lines, then rows of numbers.
#pragma once

#include <string>
#include <vector>

namespace hormodular {

struct TextMatrixRow {
  int line = 0;
  std::vector<double> values;
};

// Throws Error with file and line when a row has the wrong number of columns or a non-number.
std::vector<TextMatrixRow> parseTextMatrix(const std::string& text, const std::string& fileName, size_t columns,
                                           const std::string& columnNames);

std::string formatTextMatrix(const std::string& name, const std::vector<std::vector<double>>& rows, size_t columns,
                             const std::string& columnNames);

}  // namespace hormodular
