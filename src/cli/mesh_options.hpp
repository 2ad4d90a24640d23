// SPDX-License-Identifier: GPL-3.0-or-later
// --meshes and --mesh-folder: draw the modules as their printed parts (render, view).
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "hormodular/sim/mjcf.hpp"
#include "hormodular/sim/settings.hpp"

namespace hormodular::cli {

struct MeshCli {
  bool meshes = false;
  std::string folder;

  void addTo(CLI::App* app);
  // The meshes of `settings`' module, or nullopt when neither option was given. With --meshes alone
  // they are made with OpenSCAD in a temporary folder (removed after); --mesh-folder reads
  // module-cad's lower.stl and upper.stl there, or writes them there first.
  std::optional<ModuleMeshes> load(const SimulationSettings& settings) const;
};

}  // namespace hormodular::cli
