// SPDX-License-Identifier: GPL-3.0-or-later
// The MuJoCo backend: the compiled model (mujoco_model.hpp) and its running simulations
// (mujoco_simulation.hpp), for code that uses both.
#pragma once

#include "hormodular/sim/mujoco_model.hpp"
#include "hormodular/sim/mujoco_simulation.hpp"
