// SPDX-License-Identifier: GPL-3.0-or-later
// Gait tables (key -> A O Φ) and frequency tables (configuration ID -> f), in the Octave/Matlab
// text format of the seed (docs/spec.md §4).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "hormodular/error.hpp"
#include "hormodular/gait/gait_model.hpp"
#include "hormodular/gait/oscillator.hpp"

namespace hormodular {

class GaitTable {
 public:
  // Thesis protocol: a local ID or a leg key (< 83525); tree protocol: a place key (< 2^48).
  using Key = std::uint64_t;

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
  using Configuration = std::uint64_t;  // thesis: configuration ID; tree: signature
  void set(Configuration configuration, double frequencyHz);
  std::optional<double> find(Configuration configuration) const;
  const std::map<Configuration, double>& rows() const { return rows_; }
  bool operator==(const FrequencyTable&) const = default;

 private:
  std::map<Configuration, double> rows_;
};

// Which keys a table may hold: the thesis protocol's (local IDs and leg keys) or the tree's.
enum class KeySpace { Thesis, Tree };
inline constexpr GaitTable::Key kMaxTreeKey = (GaitTable::Key{1} << 48) - 1;

// Parsing throws Error("<file>:<line>: ...") for a bad table; warnings (|O| + A > 90) go to notes.
// A table has the columns ID A O Phi and then the gait model's own (cpg: K).
GaitTable parseGaitTable(const std::string& text, const std::string& fileName, Diagnostics* notes,
                         KeySpace keys = KeySpace::Thesis, const GaitModel& model = *defaultGaitModel());
GaitTable readGaitTable(const std::filesystem::path& file, Diagnostics* notes, KeySpace keys = KeySpace::Thesis,
                        const GaitModel& model = *defaultGaitModel());
FrequencyTable parseFrequencyTable(const std::string& text, const std::string& fileName);
FrequencyTable readFrequencyTable(const std::filesystem::path& file);

std::string formatGaitTable(const GaitTable& table, const std::string& name,
                            const GaitModel& model = *defaultGaitModel());
std::string formatFrequencyTable(const FrequencyTable& table, const std::string& name);
// Written atomically (temporary file + rename).
void writeGaitTable(const GaitTable& table, const std::filesystem::path& file,
                    const GaitModel& model = *defaultGaitModel());
void writeFrequencyTable(const FrequencyTable& table, const std::filesystem::path& file);

// Folder layout (the seed's vectorToTable.m naming): T<configurationId>.txt and frequencies.txt.
std::filesystem::path gaitTablePath(const std::filesystem::path& folder, int configurationId);
std::filesystem::path frequencyTablePath(const std::filesystem::path& folder);

}  // namespace hormodular
