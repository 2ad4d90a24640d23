// SPDX-License-Identifier: GPL-3.0-or-later
// Gait tables (key -> A O Φ) and frequency tables (configuration ID -> f), in the Octave/Matlab
// text format of the seed (SPEC §4).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "hormodular/error.hpp"
#include "hormodular/gait/oscillator.hpp"

namespace hormodular {

class GaitTable {
 public:
  using Key = std::uint32_t;

  void set(Key key, OscillatorParams params);
  std::optional<OscillatorParams> find(Key key) const;
  bool contains(Key key) const { return rows_.count(key) != 0; }
  const std::map<Key, OscillatorParams>& rows() const { return rows_; }
  bool operator==(const GaitTable&) const = default;

 private:
  std::map<Key, OscillatorParams> rows_;
};

class FrequencyTable {
 public:
  void set(int configurationId, double frequencyHz);
  std::optional<double> find(int configurationId) const;
  const std::map<int, double>& rows() const { return rows_; }
  bool operator==(const FrequencyTable&) const = default;

 private:
  std::map<int, double> rows_;
};

// Parsing throws Error("<file>:<line>: ...") for a bad table; warnings (|O| + A > 90) go to notes.
GaitTable parseGaitTable(const std::string& text, const std::string& fileName, Diagnostics* notes);
GaitTable readGaitTable(const std::filesystem::path& file, Diagnostics* notes);
FrequencyTable parseFrequencyTable(const std::string& text, const std::string& fileName);
FrequencyTable readFrequencyTable(const std::filesystem::path& file);

std::string formatGaitTable(const GaitTable& table, const std::string& name);
std::string formatFrequencyTable(const FrequencyTable& table, const std::string& name);
// Written atomically (temporary file + rename).
void writeGaitTable(const GaitTable& table, const std::filesystem::path& file);
void writeFrequencyTable(const FrequencyTable& table, const std::filesystem::path& file);

// Folder layout (the seed's vectorToTable.m naming): T<configurationId>.txt and frequencies.txt.
std::filesystem::path gaitTablePath(const std::filesystem::path& folder, int configurationId);
std::filesystem::path frequencyTablePath(const std::filesystem::path& folder);

}  // namespace hormodular
