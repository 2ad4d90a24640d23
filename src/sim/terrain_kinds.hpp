// SPDX-License-Identifier: GPL-3.0-or-later
// The built-in terrain kinds (flat, slope, rough, steps, heightmap), registered by terrain.cpp.
#pragma once

#include <string>

#include "hormodular/sim/terrain.hpp"

namespace hormodular {

std::vector<std::shared_ptr<const TerrainKind>> builtInTerrainKinds();
// Reads terrain.file (.csv or grey .png) into its rows, columns and heights.
void readHeightmapFile(Terrain& terrain, const std::string& what);

}  // namespace hormodular
