// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/gait/genotype.hpp"

#include <cmath>
#include <sstream>

#include "hormodular/files.hpp"
#include "hormodular/gait/oscillator.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular {

namespace {
// A O Phi and the model's columns, as a row names them: "A O Phi K".
std::string rowText(const std::vector<GaitColumn>& extras) {
  std::string text = "A O Phi";
  for (const auto& c : extras) text += " " + c.name;
  return text;
}
void checkExtras(const OscillatorParams& p, const std::vector<GaitColumn>& extras, const SourceLocation& where,
                 const std::string& who) {
  for (size_t i = 0; i < extras.size(); ++i)
    checkNumber(p.extra.at(i), extras[i].rule, where, who + ": " + extras[i].description + " " + extras[i].name);
}
}  // namespace

Genotype parseGenotype(const std::string& text, const std::string& fileName, int expectedModules, Diagnostics* notes,
                       bool checkRanges, std::optional<double> frequency, const GaitModel& model) {
  const auto extras = model.extraColumns();
  const size_t columns = 3 + extras.size();
  struct Row {
    int line;
    std::vector<double> values;
  };
  std::vector<Row> rows;
  std::istringstream in(text);
  std::string line;
  int lineNumber = 0;
  while (std::getline(in, line)) {
    ++lineNumber;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#' || line[first] == '%') continue;
    Row row{lineNumber, {}};
    std::istringstream fields(line);
    std::string token;
    while (fields >> token) {
      const auto value = parseNumber(token);
      if (!value) throw Error({fileName, lineNumber}, "\"" + token + "\" is not a number");
      row.values.push_back(*value);
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty())
    throw Error({fileName, 0}, "the genotype is empty (expected one \"A O Phi\" line per module, then f)");
  Genotype genotype;
  const Row& last = rows.back();
  const bool hasFrequencyRow = last.values.size() == 1;
  if (!hasFrequencyRow && !frequency)
    throw Error({fileName, last.line}, "the last line must hold the frequency f alone, found " +
                                           std::to_string(last.values.size()) +
                                           " numbers (a file of \"A O Phi\" rows only needs --frequency F)");
  if (hasFrequencyRow) {
    genotype.frequency = last.values[0];
    if (checkRanges) checkNumber(genotype.frequency, frequencyRule(), {fileName, last.line}, "frequency f");
  }
  if (frequency) genotype.frequency = *frequency;
  const size_t moduleRows = hasFrequencyRow ? rows.size() - 1 : rows.size();
  for (size_t i = 0; i < moduleRows; ++i) {
    const Row& row = rows[i];
    if (row.values.size() != columns)
      throw Error({fileName, row.line}, "module " + std::to_string(i) + ": expected " + std::to_string(columns) +
                                            " numbers (" + rowText(extras) + ": gait model " + model.name() +
                                            "), found " + std::to_string(row.values.size()));
    const OscillatorParams p{row.values[0], row.values[1], row.values[2],
                             std::vector<double>(row.values.begin() + 3, row.values.end())};
    if (checkRanges) p.check({fileName, row.line}, "module " + std::to_string(i));
    if (checkRanges) checkExtras(p, extras, {fileName, row.line}, "module " + std::to_string(i));
    if (checkRanges && !p.withinJointRange() && notes)
      notes->push_back({Diagnostic::Severity::Warning,
                        {fileName, row.line},
                        "module " + std::to_string(i) + ": |O| + A exceeds " + formatNumber(kJointLimitDeg) +
                            "; the joint will be clamped to +-" + formatNumber(kJointLimitDeg) + " degrees"});
    genotype.modules.push_back(p);
  }
  if (expectedModules >= 0 && static_cast<int>(genotype.modules.size()) != expectedModules)
    throw Error({fileName, 0}, "the genotype has " + std::to_string(genotype.modules.size()) +
                                   " module rows but the robot has " + std::to_string(expectedModules) + " modules");
  return genotype;
}

Genotype readGenotype(const std::filesystem::path& file, int expectedModules, Diagnostics* notes, bool checkRanges,
                      std::optional<double> frequency, const GaitModel& model) {
  return parseGenotype(readTextFile(file), file.string(), expectedModules, notes, checkRanges, frequency, model);
}

Genotype genotypeFromGenes(const std::vector<double>& genes, int modules, const std::string& where,
                           const GaitModel& model) {
  const auto extras = model.extraColumns();
  const size_t perModule = 3 + extras.size();
  const size_t expected = perModule * static_cast<size_t>(modules) + 1;
  if (genes.size() != expected)
    throw Error(where + ": expected " + std::to_string(expected) + " genes for " + std::to_string(modules) +
                " modules (" + rowText(extras) + " per module, then f), got " + std::to_string(genes.size()));
  Genotype genotype;
  for (int i = 0; i < modules; ++i) {
    const size_t at = perModule * static_cast<size_t>(i);
    const OscillatorParams p{genes[at], genes[at + 1], genes[at + 2],
                             std::vector<double>(genes.begin() + static_cast<long>(at) + 3,
                                                 genes.begin() + static_cast<long>(at + perModule))};
    p.check({where, 0}, "module " + std::to_string(i));
    checkExtras(p, extras, {where, 0}, "module " + std::to_string(i));
    genotype.modules.push_back(p);
  }
  genotype.frequency = genes.back();
  checkNumber(genotype.frequency, frequencyRule(), {where, 0}, "frequency f");
  return genotype;
}

Genotype parseGeneVector(const std::string& text, const std::string& fileName, int modules) {
  std::vector<double> genes;
  std::istringstream in(text);
  std::string line;
  int lineNumber = 0;
  int firstLine = 0;
  while (std::getline(in, line)) {
    ++lineNumber;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#' || line[first] == '%') continue;
    if (const size_t open = line.find('['); open != std::string::npos) line = line.substr(open + 1);  // "v = [ ..."
    bool afterSeparator = false;  // "1, , 2" or "1,,2" is a gene left out, not a vector to shorten
    for (char& ch : line) {
      const bool separator = ch == ',' || ch == ';';
      if (separator && afterSeparator)
        throw Error({fileName, lineNumber}, "two separators with no number between them (a gene left out?)");
      if (separator)
        afterSeparator = true;
      else if (ch != ' ' && ch != '\t' && ch != '\r')
        afterSeparator = false;
      if (separator || ch == ']' || ch == '\r') ch = ' ';
    }
    std::istringstream fields(line);
    std::string token;
    while (fields >> token) {
      const auto value = parseNumber(token);
      if (!value) throw Error({fileName, lineNumber}, "\"" + token + "\" is not a number");
      if (!firstLine) firstLine = lineNumber;
      genes.push_back(*value);
    }
  }
  const size_t expected = 3 * static_cast<size_t>(modules) + 1;
  if (genes.size() != expected)
    throw Error({fileName, firstLine}, "expected " + std::to_string(expected) + " genes for " +
                                           std::to_string(modules) + " modules (A O Phi per module, then f), found " +
                                           std::to_string(genes.size()));
  Genotype genotype;
  for (size_t i = 0; i + 1 < genes.size(); i += 3) genotype.modules.push_back({genes[i], genes[i + 1], genes[i + 2]});
  genotype.frequency = genes.back();
  return genotype;
}

std::string formatGenotype(const Genotype& genotype) {
  std::ostringstream out;
  const bool extras = !genotype.modules.empty() && !genotype.modules.front().extra.empty();
  out << (extras ? "# hormodular genotype: one line per module (A O Phi in degrees, then the gait model's columns), "
                   "then the frequency f (Hz)\n"
                 : "# hormodular genotype: one line per module (A O Phi, degrees), then the frequency f (Hz)\n");
  for (const auto& p : genotype.modules) {
    out << formatNumber(p.amplitude) << ' ' << formatNumber(p.offset) << ' ' << formatNumber(p.phase);
    for (double v : p.extra) out << ' ' << formatNumber(v);
    out << "\n";
  }
  out << formatNumber(genotype.frequency) << "\n";
  return out.str();
}

void writeGenotype(const Genotype& genotype, const std::filesystem::path& file) {
  writeFileAtomically(file, formatGenotype(genotype));
}

}  // namespace hormodular
