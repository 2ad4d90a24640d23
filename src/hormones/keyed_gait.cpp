// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/hormones/keyed_gait.hpp"

#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol.hpp"

namespace hormodular {

KeyedGait keyGenotype(const RobotPtr& robot, const Genotype& genotype) {
  if (static_cast<int>(genotype.modules.size()) != robot->moduleCount())
    throw Error("the genotype has " + std::to_string(genotype.modules.size()) + " modules, the robot " +
                std::to_string(robot->moduleCount()));
  const ProtocolOutcome outcome = runProtocolDry(robot);
  if (!outcome.configurationId)
    throw Error({robot->sourceFile(), 0}, "the hormone protocol does not recognise this robot (the head heard " +
                                              std::to_string(outcome.unrecognisedLegCount.value_or(0)) +
                                              " limbs), so its gait cannot be keyed");
  KeyedGait gait;
  gait.configurationId = *outcome.configurationId;
  gait.frequency = genotype.frequency;
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    const auto& key = outcome.modules[i].key;
    if (!key) throw Error("module " + std::to_string(i) + " gets no gait-table key from the protocol");
    const OscillatorParams& params = genotype.modules[i];
    if (const auto existing = gait.table.find(*key); existing && *existing != params)
      throw Error("modules share the key " + std::to_string(*key) + " but have different parameters (module " +
                  std::to_string(i) + ")");
    gait.table.set(*key, params);
  }
  return gait;
}

void writeKeyedGait(const KeyedGait& gait, const std::filesystem::path& folder) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec || !std::filesystem::is_directory(folder))
    throw Error({folder.string(), 0}, "cannot make the gait folder" + (ec ? ": " + ec.message() : ": it is not a folder"));
  FrequencyTable frequencies;
  const auto frequencyFile = frequencyTablePath(folder);
  if (std::filesystem::exists(frequencyFile)) frequencies = readFrequencyTable(frequencyFile);
  frequencies.set(gait.configurationId, gait.frequency);
  writeGaitTable(gait.table, gaitTablePath(folder, gait.configurationId));
  writeFrequencyTable(frequencies, frequencyFile);
}

}  // namespace hormodular
