// SPDX-License-Identifier: GPL-3.0-or-later
// The one default step of a run: MuJoCo's timestep (SimulationSettings::timestep, chosen from
// measurements, docs/simulation.md) and the step of a backend that has none of its own
// (RobotBackend::stepPeriod(), which an unset RunOptions::controlPeriod takes).
#pragma once

namespace hormodular {

inline constexpr double kDefaultStepPeriod = 0.005;  // s
// t_comm: the period at which modules exchange hormones, the thesis' 100 ms (every option, request
// and setting that has a communication period starts from it).
inline constexpr double kDefaultCommunicationPeriod = 0.1;  // s

}  // namespace hormodular
