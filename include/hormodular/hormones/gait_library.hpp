// SPDX-License-Identifier: GPL-3.0-or-later
// The gait tables every module carries: one table per configuration ID plus the frequencies.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/gait/tables.hpp"

namespace hormodular {

struct GaitLibrary {
  std::map<int, GaitTable> tables;  // configuration ID -> table
  FrequencyTable frequencies;
  std::map<int, std::filesystem::path> tableSources;  // configuration ID -> the file its table came from
  std::filesystem::path frequencySource;             // the file the frequencies were read from

  // The parameters and frequency for a key of a configuration, if both are there.
  struct Entry {
    OscillatorParams params;
    double frequency = 0;
  };
  std::optional<Entry> find(int configurationId, GaitTable::Key key) const;
};

// Which configuration a gait table file in a gait folder belongs to: T<configurationID>.txt, or
// the seed's names for the thesis robots (multidof-7-tripod-gaittable.txt, …; SPEC §4).
std::optional<int> configurationOfTableFile(const std::string& fileName);
std::string seedTableFileName(int configurationId);  // "multidof-7-tripod-gaittable.txt"

// Reads every gait table in `folder` and the frequency table: the first of `frequencyTables` that
// exists (folder/frequencies.txt when the list is empty). Throws Error when the folder has no
// table, two files hold the same configuration, or no frequency table is found.
GaitLibrary readGaitLibrary(const std::filesystem::path& folder, const std::vector<std::filesystem::path>& frequencyTables,
                            Diagnostics* notes);

}  // namespace hormodular
