// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/gait/tables.hpp"

#include <cmath>

#include "gait/text_matrix.hpp"
#include "hormodular/files.hpp"
#include "hormodular/gait/oscillator.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/topology/local_id.hpp"

namespace hormodular {

namespace {
constexpr const char* kFrequencyColumns = "configurationID f";
// Local IDs, then the leg keys 17^4 + discriminator.
constexpr double kMaxThesisKey = kLocalIdCount + kConnectorCount - 1;

bool isWhole(double v) {
  return v == std::floor(v);
}
}  // namespace

void GaitTable::set(Key key, OscillatorParams params) {
  rows_[key] = params;
}

std::optional<OscillatorParams> GaitTable::find(Key key) const {
  const auto it = rows_.find(key);
  if (it == rows_.end()) return std::nullopt;
  return it->second;
}

void FrequencyTable::set(Configuration configuration, double frequencyHz) {
  rows_[configuration] = frequencyHz;
}

std::optional<double> FrequencyTable::find(Configuration configuration) const {
  const auto it = rows_.find(configuration);
  if (it == rows_.end()) return std::nullopt;
  return it->second;
}

GaitTable parseGaitTable(const std::string& text, const std::string& fileName, Diagnostics* notes, KeySpace keys,
                         const GaitModel& model) {
  const double maxKey = keys == KeySpace::Thesis ? kMaxThesisKey : static_cast<double>(kMaxTreeKey);
  const char* keyKind = keys == KeySpace::Thesis ? "a local ID or leg key" : "a tree-protocol key";
  GaitTable table;
  std::map<GaitTable::Key, int> firstLine;
  const auto extras = model.extraColumns();
  const std::string columnNames = gaitTableColumnsText(model) + ": gait model " + model.name();
  for (const auto& row : parseTextMatrix(text, fileName, 4 + extras.size(), columnNames)) {
    const double id = row.values[0];
    if (!isWhole(id) || id < 0 || id > maxKey)
      throw Error({fileName, row.line}, "ID " + formatNumber(id) + " is not " + keyKind + " (a whole number in 0.." +
                                            formatNumber(maxKey) + ")");
    const auto key = static_cast<GaitTable::Key>(id);
    if (const auto it = firstLine.find(key); it != firstLine.end())
      throw Error({fileName, row.line},
                  "duplicate ID " + std::to_string(key) + " (first at line " + std::to_string(it->second) + ")");
    firstLine[key] = row.line;
    const OscillatorParams params{row.values[1], row.values[2], row.values[3],
                                  std::vector<double>(row.values.begin() + 4, row.values.end())};
    params.check({fileName, row.line}, "ID " + std::to_string(key));
    for (size_t i = 0; i < extras.size(); ++i)
      checkNumber(params.extra[i], extras[i].rule, {fileName, row.line},
                  "ID " + std::to_string(key) + ": " + extras[i].description + " " + extras[i].name);
    if (!params.withinJointRange() && notes)
      notes->push_back({Diagnostic::Severity::Warning,
                        {fileName, row.line},
                        "ID " + std::to_string(key) +
                            ": |O| + A = " + formatNumber(std::abs(params.offset) + params.amplitude) + " exceeds " +
                            formatNumber(kJointLimitDeg) + "; the joint will be clamped to +-" +
                            formatNumber(kJointLimitDeg) + " degrees"});
    table.set(key, params);
  }
  return table;
}

GaitTable readGaitTable(const std::filesystem::path& file, Diagnostics* notes, KeySpace keys, const GaitModel& model) {
  return parseGaitTable(readTextFile(file), file.string(), notes, keys, model);
}

FrequencyTable parseFrequencyTable(const std::string& text, const std::string& fileName) {
  FrequencyTable table;
  std::map<FrequencyTable::Configuration, int> firstLine;
  for (const auto& row : parseTextMatrix(text, fileName, 2, kFrequencyColumns)) {
    const double id = row.values[0];
    if (!isWhole(id) || id < 0 || id > 1000000)
      throw Error({fileName, row.line}, "configuration ID " + formatNumber(id) + " is not a whole number >= 0");
    const auto config = static_cast<FrequencyTable::Configuration>(id);
    if (const auto it = firstLine.find(config); it != firstLine.end())
      throw Error({fileName, row.line}, "duplicate configuration ID " + std::to_string(config) + " (first at line " +
                                            std::to_string(it->second) + ")");
    firstLine[config] = row.line;
    checkNumber(row.values[1], frequencyRule(), {fileName, row.line}, "frequency f");
    table.set(config, row.values[1]);
  }
  return table;
}

FrequencyTable readFrequencyTable(const std::filesystem::path& file) {
  return parseFrequencyTable(readTextFile(file), file.string());
}

std::string formatGaitTable(const GaitTable& table, const std::string& name, const GaitModel& model) {
  const size_t extras = model.extraColumns().size();
  std::vector<std::vector<double>> rows;
  for (const auto& [key, p] : table.rows()) {
    rows.push_back({static_cast<double>(key), p.amplitude, p.offset, p.phase});
    for (size_t i = 0; i < extras; ++i) rows.back().push_back(extraValue(model, p, i));
  }
  return formatTextMatrix(name, rows, 4 + extras, gaitTableColumnsText(model));
}

std::string formatFrequencyTable(const FrequencyTable& table, const std::string& name) {
  std::vector<std::vector<double>> rows;
  for (const auto& [config, f] : table.rows()) rows.push_back({static_cast<double>(config), f});
  return formatTextMatrix(name, rows, 2, kFrequencyColumns);
}

void writeGaitTable(const GaitTable& table, const std::filesystem::path& file, const GaitModel& model) {
  writeFileAtomically(file, formatGaitTable(table, file.stem().string(), model));
}

void writeFrequencyTable(const FrequencyTable& table, const std::filesystem::path& file) {
  writeFileAtomically(file, formatFrequencyTable(table, file.stem().string()));
}

std::filesystem::path gaitTablePath(const std::filesystem::path& folder, int configurationId) {
  return folder / ("T" + std::to_string(configurationId) + ".txt");
}

std::filesystem::path frequencyTablePath(const std::filesystem::path& folder) {
  return folder / "frequencies.txt";
}

}  // namespace hormodular
