// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include "hormodular/gait/genotype.hpp"

namespace hormodular {

// One gait family for robots of any size, so that costs compare across sizes: every module swings
// 30° around 0 at 1 Hz, the phase advancing 60° per module index (a travelling wave on a snake).
Genotype travellingWaveGait(int modules);

}  // namespace hormodular
