// SPDX-License-Identifier: GPL-3.0-or-later
// The modules the simulation can be built of, each derived from the printable module's description
// (servo, board, horn: deriveModule), so that the CAD and the simulation share one set of
// dimensions. The list is data: hardware/modules.json, compiled in.
#pragma once

#include <string>
#include <vector>

#include "hormodular/cad/module_cad.hpp"
#include "hormodular/topology/module_geometry.hpp"

namespace hormodular::cad {

inline constexpr double kPlaDensity = 1.24;  // g/cm³, printed PLA

// The simulated module of a printable one, to 0.1 mm: the outer box is the assembly's (side ×
// side × assembled height, hinge in the middle), the side connectors sit where the CAD drills them.
// Masses and servo values are the caller's (see simulatedModule).
ModuleShape outerShape(const ModuleGeometry& module, const std::string& name);

// "thesis" (the default: the S3003 module's box with the values the thesis simulated — 25 g per
// half, 0.4 N·m, 4.5 rad/s, side connectors at the centre of the head's side faces),
// "futaba-s3003", "towerpro-sg90" (the printed modules: masses from the printed volume, PLA density
// and infill plus servo and board; the servo's datasheet torque and speed). Throws Error listing
// the names for any other.
const ModuleShape& simulatedModule(const std::string& name);
const ModuleShape& defaultModule();  // "thesis"
std::vector<std::string> simulatedModuleNames();

// What a simulated module is made of (for tests and the README): the entry of
// hardware/modules.json.
struct ModuleRecipe {
  std::string name, servo, board, horn;
  double infill = 1;
  double lowerVolumeCm3 = 0, upperVolumeCm3 = 0;  // measured on the STL (0 for thesis)
};
ModuleRecipe moduleRecipe(const std::string& name);

}  // namespace hormodular::cad
