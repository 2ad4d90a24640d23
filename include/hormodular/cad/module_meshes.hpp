// SPDX-License-Identifier: GPL-3.0-or-later
// The printed parts as the simulation's visual meshes: the lower part is the body half, the upper
// part the head half, moved from the CAD's frames into the simulated module's frame (hinge at the
// origin, long axis +Y, hinge axis X; metres).
#pragma once

#include <filesystem>

#include "hormodular/cad/mesh.hpp"
#include "hormodular/cad/module_cad.hpp"

namespace hormodular::cad {

struct HalfMeshes {
  Mesh body, head;
};

// `lower` and `upper` as module-cad writes them (laid flat for printing).
HalfMeshes halfMeshes(const ModuleGeometry& module, const Mesh& lower, const Mesh& upper);

// lower.stl and upper.stl of `module` in `folder`: read when there (module-cad's output; throws
// Error when their size is not this module's), else written there with OpenSCAD (throws Error
// saying how to install it when it is missing).
HalfMeshes printedHalfMeshes(const ModuleGeometry& module, const std::filesystem::path& folder);

}  // namespace hormodular::cad
