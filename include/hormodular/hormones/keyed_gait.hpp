// SPDX-License-Identifier: GPL-3.0-or-later
// Turns a genotype (parameters by module index) into a gait table keyed the way the hormone
// protocol will look it up — the seed's vectorToTable.m, without Octave.
#pragma once

#include "hormodular/gait/genotype.hpp"
#include "hormodular/gait/tables.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

struct KeyedGait {
  int configurationId = 0;
  GaitTable table;
  double frequency = 0;
};

// Throws Error when the protocol does not recognise the robot, or when two modules that share a
// key were given different parameters.
KeyedGait keyGenotype(const RobotPtr& robot, const Genotype& genotype);

// Writes T<id>.txt and frequencies.txt into `folder` (created if needed). An existing
// frequencies.txt keeps its rows for other configurations.
void writeKeyedGait(const KeyedGait& gait, const std::filesystem::path& folder);

}  // namespace hormodular
