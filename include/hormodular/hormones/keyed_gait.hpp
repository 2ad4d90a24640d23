// SPDX-License-Identifier: GPL-3.0-or-later
// Turns a genotype (parameters by module index) into a gait table keyed the way a hormone
// protocol will look it up — the seed's vectorToTable.m, without Octave — and back.
#pragma once

#include "hormodular/gait/genotype.hpp"
#include "hormodular/gait/tables.hpp"
#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

struct KeyedGait {
  Protocol protocol = Protocol::thesis();
  std::uint64_t configuration = 0;  // thesis: configuration ID; tree: signature
  std::string robotName;
  GaitTable table;
  double frequency = 0;
  GaitModelPtr model = defaultGaitModel();  // what the table's columns are for
};

// Throws Error when the protocol does not recognise the robot, or when two modules that share a
// key were given different parameters.
KeyedGait keyGenotype(const RobotPtr& robot, const Genotype& genotype, Protocol protocol);

// The configuration `protocol` names for `robot`, with an empty table: what decides the gait files
// (keyedGaitOutputs) before any genotype exists. Throws Error when the protocol does not recognise it.
KeyedGait keyedConfiguration(const RobotPtr& robot, Protocol protocol);

// Where writeKeyedGait() writes. A gait folder keyed for the other protocol is refused. A run
// folder (evolve) was checked when the run was made: files of the user's that `--force` kept
// there (another T*.txt beside a tree-protocol run's index.txt) are left as they are.
enum class GaitFolderKind { Gaits, Run };

// Thesis: writes T<id>.txt and frequencies.txt into `folder` (an existing frequencies.txt keeps
// its rows for other configurations). Tree: the table and its index.txt line. The folder is
// created if needed.
void writeKeyedGait(const KeyedGait& gait, const std::filesystem::path& folder,
                    GaitFolderKind kind = GaitFolderKind::Gaits);
// The files writeKeyedGait() writes.
std::vector<std::filesystem::path> keyedGaitOutputs(const KeyedGait& gait, const std::filesystem::path& folder);

// Which parameter set each module runs when every key gets one set: sets numbered in order of
// their key's first module, so unique keys give the identity.
struct KeySets {
  std::vector<GaitTable::Key> keys;  // by set
  std::vector<int> setOfModule;      // by module index
  int count() const { return static_cast<int>(keys.size()); }
};
KeySets keySets(const std::vector<GaitTable::Key>& keyOfModule);

}  // namespace hormodular
