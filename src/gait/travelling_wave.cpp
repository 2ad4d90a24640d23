// SPDX-License-Identifier: GPL-3.0-or-later
#include "gait/travelling_wave.hpp"

namespace hormodular {

Genotype travellingWaveGait(int modules) {
  Genotype gait;
  gait.frequency = 1.0;
  for (int i = 0; i < modules; ++i) gait.modules.push_back({30.0, 0.0, static_cast<double>((60 * i) % 360)});
  return gait;
}

}  // namespace hormodular
