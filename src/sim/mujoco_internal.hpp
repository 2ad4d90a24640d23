// SPDX-License-Identifier: GPL-3.0-or-later
// MuJoCo's compiler and error handlers, for the sim package and its tests.
#pragma once

#include <string>

#include "hormodular/sim/mujoco_backend.hpp"

namespace hormodular {

// Compiles MJCF text with MuJoCo; throws Error (never exits, never writes MUJOCO_LOG.TXT) when
// MuJoCo rejects it. The caller owns the result (mj_deleteModel).
mjModel_* compileMjcf(const Mjcf& mjcf, const std::string& origin);
mjModel_* compileMjcf(const std::string& mjcf, const std::string& origin);

// Installs MuJoCo error/warning handlers that turn them into hormodular::Error (once per process).
void installMujocoHandlers();

}  // namespace hormodular
