// SPDX-License-Identifier: GPL-3.0-or-later
// The gait tables every module carries: one table per configuration ID plus the frequencies.
#pragma once

#include <filesystem>
#include <map>
#include <optional>

#include "hormodular/gait/tables.hpp"

namespace hormodular {

struct GaitLibrary {
  std::map<int, GaitTable> tables;  // configuration ID -> table
  FrequencyTable frequencies;

  // The parameters and frequency for a key of a configuration, if both are there.
  struct Entry {
    OscillatorParams params;
    double frequency = 0;
  };
  std::optional<Entry> find(int configurationId, GaitTable::Key key) const;
};

// Reads every T<id>.txt in `folder` and the frequency table (`frequencyFile`, or
// folder/frequencies.txt). Throws Error when the folder has no table or the frequencies are missing.
GaitLibrary readGaitLibrary(const std::filesystem::path& folder, const std::optional<std::filesystem::path>& frequencyFile,
                            Diagnostics* notes);

}  // namespace hormodular
