// SPDX-License-Identifier: GPL-3.0-or-later
// Running OpenSCAD (Debian's `openscad`, headless) on the generated sources.
#pragma once

#include <filesystem>
#include <optional>

namespace hormodular::cad {

// The openscad program on PATH, if any.
std::optional<std::filesystem::path> findOpenscad();

// Writes `stl` from `scad` (through a temporary file beside it, renamed when complete); throws
// Error with OpenSCAD's log when it fails.
void renderStl(const std::filesystem::path& openscad, const std::filesystem::path& scad,
               const std::filesystem::path& stl);

}  // namespace hormodular::cad
