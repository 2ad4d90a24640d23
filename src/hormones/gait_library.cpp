// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/gait_library.hpp"

#include <algorithm>

#include <cctype>

namespace hormodular {

std::optional<GaitLibrary::Entry> GaitLibrary::find(int configurationId, GaitTable::Key key) const {
  const auto table = tables.find(configurationId);
  if (table == tables.end()) return std::nullopt;
  const auto params = table->second.find(key);
  const auto frequency = frequencies.find(configurationId);
  if (!params || !frequency) return std::nullopt;
  return Entry{*params, *frequency};
}

GaitLibrary readGaitLibrary(const std::filesystem::path& folder, const std::optional<std::filesystem::path>& frequencyFile,
                            Diagnostics* notes) {
  if (!std::filesystem::is_directory(folder)) throw Error({folder.string(), 0}, "the gait table folder does not exist");
  GaitLibrary library;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    const std::string file = entry.path().filename().string();  // T<digits>.txt
    if (!entry.is_regular_file() || file.size() < 6 || file[0] != 'T' || !file.ends_with(".txt")) continue;
    const std::string digits = file.substr(1, file.size() - 5);
    if (digits.size() > 6 || !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
      continue;
    library.tables[std::stoi(digits)] = readGaitTable(entry.path(), notes);
  }
  if (library.tables.empty())
    throw Error({folder.string(), 0}, "no gait tables here (expected T<configurationID>.txt, e.g. T1.txt)");
  const auto frequencies = frequencyFile.value_or(frequencyTablePath(folder));
  if (!std::filesystem::exists(frequencies)) throw Error({frequencies.string(), 0}, "the frequency table does not exist");
  library.frequencies = readFrequencyTable(frequencies);
  return library;
}

}  // namespace hormodular
