// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/cad/module_meshes.hpp"

#include <cmath>

#include "hormodular/cad/openscad.hpp"
#include "hormodular/error.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular::cad {

namespace fs = std::filesystem;

namespace {

// Every vertex through `to`; the frames are proper rotations, so the winding stays outward.
template <class Transform>
Mesh transformed(const Mesh& mesh, Transform to) {
  Mesh out;
  out.triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) out.triangles.push_back({to(t[0]), to(t[1]), to(t[2])});
  return out;
}

void checkPart(const Mesh& mesh, const ModuleGeometry& module, const fs::path& file) {
  const Vec3 size = mesh.bounds().size();
  if (mesh.triangles.empty() || std::abs(size[0] - module.side) > 0.5 || std::abs(size[1] - module.side) > 0.5)
    throw Error({file.string(), 0}, "measures " + formatNumber(size[0]) + " x " + formatNumber(size[1]) +
                                        " mm across, not the " + formatNumber(module.side) + " mm of the " +
                                        module.servo.name + " module with board " + module.board.name +
                                        ": write this module's parts with `hormodular module-cad --servo " +
                                        module.servo.name + " --board " + module.board.name + " -o FOLDER`");
}

}  // namespace

HalfMeshes halfMeshes(const ModuleGeometry& module, const Mesh& lower, const Mesh& upper) {
  const double hinge = module.hingeHeight;
  // Assembly frame (x hinge axis, z long axis, hinge at z = H) to the module frame: (x, z − H, −y).
  // The lower part is printed in the assembly frame; the upper one turned over, (x, −y, 2H − z).
  return {transformed(lower,
                      [hinge](const Vec3& p) {
                        return Vec3{p[0] / 1000, (p[2] - hinge) / 1000, -p[1] / 1000};
                      }),
          transformed(upper, [hinge](const Vec3& p) {
            return Vec3{p[0] / 1000, (hinge - p[2]) / 1000, p[1] / 1000};
          })};
}

HalfMeshes printedHalfMeshes(const ModuleGeometry& module, const fs::path& folder) {
  const fs::path lower = folder / "lower.stl", upper = folder / "upper.stl";
  if (!fs::exists(lower) || !fs::exists(upper)) {
    const auto openscad = findOpenscad();
    if (!openscad)
      throw Error(
          "openscad is not installed (apt-get install openscad, or ./run deps): the module's "
          "meshes are "
          "made with it. Or give --mesh-folder a folder that holds lower.stl and upper.stl written "
          "by "
          "`hormodular module-cad` on a machine that has it");
    fs::create_directories(folder);
    for (const auto& [part, stl] : {std::pair{Part::Lower, lower}, std::pair{Part::Upper, upper}}) {
      const fs::path scad = folder / (partName(part) + ".scad");
      writeFileAtomically(scad, moduleScad(module, part, false));
      renderStl(*openscad, scad, stl);
    }
  }
  const Mesh lowerMesh = readStl(lower), upperMesh = readStl(upper);
  checkPart(lowerMesh, module, lower);
  checkPart(upperMesh, module, upper);
  return halfMeshes(module, lowerMesh, upperMesh);
}

}  // namespace hormodular::cad
