// SPDX-License-Identifier: GPL-3.0-or-later
// The one default step of a run: MuJoCo's timestep (SimulationSettings::timestep, chosen from
// measurements, docs/simulation.md) and the control period (RunOptions::controlPeriod), so that the two
// defaults always fit together.
#pragma once

namespace hormodular {

inline constexpr double kDefaultStepPeriod = 0.005;  // s

}  // namespace hormodular
