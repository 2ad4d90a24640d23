// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/gait_library.hpp"

#include <algorithm>

#include <cctype>

#include "hormodular/hormones/protocol.hpp"

namespace hormodular {

std::optional<GaitLibrary::Entry> GaitLibrary::find(int configurationId, GaitTable::Key key) const {
  const auto table = tables.find(configurationId);
  if (table == tables.end()) return std::nullopt;
  const auto params = table->second.find(key);
  const auto frequency = frequencies.find(configurationId);
  if (!params || !frequency) return std::nullopt;
  return Entry{*params, *frequency};
}

std::optional<int> configurationOfTableFile(const std::string& fileName) {
  if (fileName.size() >= 6 && fileName[0] == 'T' && fileName.ends_with(".txt")) {
    const std::string digits = fileName.substr(1, fileName.size() - 5);
    if (digits.size() <= 6 && std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
      return std::stoi(digits);
  }
  for (int id : {protocol::kMultiDof11, protocol::kTripod, protocol::kQuad})
    if (fileName == seedTableFileName(id)) return id;
  return std::nullopt;
}

std::string seedTableFileName(int configurationId) {
  std::string name = protocol::configurationName(configurationId);
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  return name + "-gaittable.txt";
}

GaitLibrary readGaitLibrary(const std::filesystem::path& folder, const std::vector<std::filesystem::path>& frequencyTables,
                            Diagnostics* notes) {
  if (!std::filesystem::is_directory(folder)) throw Error({folder.string(), 0}, "the gait table folder does not exist");
  GaitLibrary library;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) files.push_back(entry.path());
  std::sort(files.begin(), files.end());  // directory order is not defined; reading order decides which file is named
  for (const auto& file : files) {
    const auto id = configurationOfTableFile(file.filename().string());
    if (!id || !std::filesystem::is_regular_file(file)) continue;
    if (const auto other = library.tableSources.find(*id); other != library.tableSources.end())
      throw Error({file.string(), 0}, "a second gait table for configuration " + std::to_string(*id) + " (" +
                                          protocol::configurationName(*id) + "; the first is " +
                                          other->second.filename().string() + "): keep one");
    library.tableSources[*id] = file;
    library.tables[*id] = readGaitTable(file, notes);
  }
  if (library.tables.empty())
    throw Error({folder.string(), 0}, "no gait tables here (expected T<configurationID>.txt, e.g. T1.txt, or the seed's " +
                                          seedTableFileName(protocol::kTripod) + ")");
  const std::vector<std::filesystem::path> candidates =
      frequencyTables.empty() ? std::vector{frequencyTablePath(folder)} : frequencyTables;
  const auto found = std::find_if(candidates.begin(), candidates.end(),
                                  [](const auto& p) { return std::filesystem::is_regular_file(p); });
  if (found == candidates.end()) {
    std::string tried;
    for (const auto& p : candidates) tried += (tried.empty() ? "" : ", ") + p.string();
    throw Error({folder.string(), 0}, "no frequency table (looked for " + tried + ")");
  }
  library.frequencies = readFrequencyTable(*found);
  library.frequencySource = *found;
  return library;
}

}  // namespace hormodular
