// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/keyed_gait.hpp"

#include <map>
#include <optional>

#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"

namespace hormodular {

KeyedGait keyedConfiguration(const RobotPtr& robot, Protocol protocol) {
  const ProtocolOutcome outcome = runProtocolDry(robot, ModuleProgramSetup{protocol, nullptr});
  protocolKeys(outcome, *robot);  // throws when the protocol does not recognise the robot
  KeyedGait gait;
  gait.protocol = protocol;
  gait.configuration = *outcome.configuration;
  gait.robotName = robot->name();
  return gait;
}

KeyedGait keyGenotype(const RobotPtr& robot, const Genotype& genotype, Protocol protocol) {
  if (static_cast<int>(genotype.modules.size()) != robot->moduleCount())
    throw Error("the genotype has " + std::to_string(genotype.modules.size()) + " modules, the robot " +
                std::to_string(robot->moduleCount()));
  const ProtocolOutcome outcome = runProtocolDry(robot, ModuleProgramSetup{protocol, nullptr});
  const auto keys = protocolKeys(outcome, *robot);
  KeyedGait gait;
  gait.protocol = protocol;
  gait.configuration = *outcome.configuration;
  gait.robotName = robot->name();
  gait.frequency = genotype.frequency;
  for (size_t i = 0; i < keys.size(); ++i) {
    const OscillatorParams& params = genotype.modules[i];
    if (const auto existing = gait.table.find(keys[i]); existing && *existing != params)
      throw Error("modules share the key " + std::to_string(keys[i]) + " but have different parameters (module " +
                  std::to_string(i) + ")");
    gait.table.set(keys[i], params);
  }
  return gait;
}

void writeKeyedGait(const KeyedGait& gait, const std::filesystem::path& folder, GaitFolderKind kind) {
  std::error_code ec;
  if (std::filesystem::exists(std::filesystem::symlink_status(folder, ec)) &&
      !std::filesystem::is_directory(folder, ec))
    throw Error({folder.string(), 0}, "cannot make the gait folder: it is not a folder");
  const bool exists = std::filesystem::is_directory(folder);
  const std::optional<Protocol> keyedFor = exists ? std::optional(gaitFolderProtocol(folder)) : std::nullopt;
  if (gait.protocol.usesIndex()) {
    if (kind == GaitFolderKind::Gaits && keyedFor && !keyedFor->usesIndex()) {
      for (const auto& entry : std::filesystem::directory_iterator(folder))
        if (configurationOfTableFile(entry.path().filename().string()))
          throw Error({folder.string(), 0}, "holds thesis-protocol gait tables (" + entry.path().filename().string() +
                                                "): write tree-protocol gaits into another folder");
    }
    if (keyedFor && keyedFor->usesIndex() && !(*keyedFor == gait.protocol))
      throw Error({folder.string(), 0}, "is keyed for the " + keyedFor->name() + " protocol (index.txt): write " +
                                            gait.protocol.name() + "-protocol gaits into another folder");
    writeTreeGait(folder, gait.configuration, gait.robotName, gait.table, gait.frequency, *gait.model, gait.protocol);
    return;
  }
  if (keyedFor && keyedFor->usesIndex())
    throw Error({folder.string(), 0},
                "is a tree-protocol gait folder (index.txt): write thesis gaits into another folder");
  std::filesystem::create_directories(folder, ec);
  if (ec) throw Error({folder.string(), 0}, "cannot make the gait folder: " + ec.message());
  FrequencyTable frequencies;
  const auto frequencyFile = frequencyTablePath(folder);
  const auto tableFile = gaitTablePath(folder, static_cast<int>(gait.configuration));
  checkGaitFileReplaceable(frequencyFile, GaitFile::FrequencyTable);
  checkGaitFileReplaceable(tableFile, GaitFile::Table);
  claimGaitFolderModel(folder, *gait.model,
                       std::filesystem::exists(std::filesystem::symlink_status(frequencyFile, ec)));
  if (std::filesystem::exists(frequencyFile)) frequencies = readFrequencyTable(frequencyFile);
  frequencies.set(gait.configuration, gait.frequency);
  writeGaitTable(gait.table, tableFile, *gait.model);
  writeFrequencyTable(frequencies, frequencyFile);
}

std::vector<std::filesystem::path> keyedGaitOutputs(const KeyedGait& gait, const std::filesystem::path& folder) {
  // Pushed one by one: a conditional between two initializer lists ends the lists' lifetime early
  // under GCC 12 (AddressSanitizer's stack-use-after-scope).
  std::vector<std::filesystem::path> files;
  if (gait.protocol.usesIndex()) {
    files.push_back(folder / kTreeIndexFile);
    files.push_back(treeTablePath(folder, gait.configuration, gait.robotName));
  } else {
    files.push_back(gaitTablePath(folder, static_cast<int>(gait.configuration)));
    files.push_back(frequencyTablePath(folder));
  }
  if (gait.model->name() != kDefaultGaitModelName) files.push_back(folder / kGaitModelFile);
  return files;
}

KeySets keySets(const std::vector<GaitTable::Key>& keyOfModule) {
  KeySets sets;
  std::map<GaitTable::Key, int> setOfKey;
  for (const auto key : keyOfModule) {
    const auto [it, inserted] = setOfKey.emplace(key, sets.count());
    if (inserted) sets.keys.push_back(key);
    sets.setOfModule.push_back(it->second);
  }
  return sets;
}

}  // namespace hormodular
