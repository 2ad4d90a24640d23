// SPDX-License-Identifier: GPL-3.0-or-later
// The ground a robot walks on (--terrain, docs/spec.md §6.7): a value, parsed once from its spec,
// so a run never re-reads a heightmap file. The MJCF generator turns it into MuJoCo's floor: a
// plane (flat, slope) or a height field (rough, steps, heightmap), always the geom "floor".
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hormodular {

enum class TerrainKind { Flat, Slope, Rough, Steps, Heightmap };

struct Terrain {
  TerrainKind kind = TerrainKind::Flat;
  double slopeDeg = 0;     // slope: tilt, in [0, 45]
  double azimuthDeg = 0;   // slope: the direction it rises towards, from +x (the robot file's x) towards +y
  double amplitude = 0;    // rough: heights within ±amplitude, m
  double wavelength = 0;   // rough: the lattice spacing of the smooth noise, m
  std::uint64_t seed = 1;  // rough: the noise's seed
  double stepHeight = 0;   // steps: the rise of one step, m
  double stepDepth = 0;    // steps: the run of one step, m
  // heightmap: the user's ground, heights in [0, 1] by row (row 0 is the +y edge, as a map is
  // read) and column (along +x), scaled to maxHeight over sizeX × sizeY metres around the start.
  std::string file;
  double sizeX = 0, sizeY = 0, maxHeight = 0;
  int rows = 0, columns = 0;
  std::vector<double> heights;
  std::optional<double> friction;  // the ground's own sliding friction; nullopt: the settings' friction

  bool flat() const { return kind == TerrainKind::Flat && !friction; }
  bool operator==(const Terrain&) const = default;
};

// Parses a terrain spec (docs/spec.md §6.7): flat, slope:DEG[:AZIMUTH_DEG],
// rough:AMPLITUDE_M:WAVELENGTH_M[:SEED], steps:HEIGHT_M:DEPTH_M,
// heightmap:FILE:SIZE_X_M:SIZE_Y_M:MAX_HEIGHT_M (a CSV of heights in [0, 1] or a grey PNG of 1–16 bits, read exactly),
// each optionally followed by ",friction=F". Reads a heightmap's file now. Throws Error naming
// `what` (the flag), or the file and line, for anything out of range.
Terrain parseTerrain(const std::string& spec, const std::string& what = "--terrain");
// Each rough terrain of `terrains` as `count` grounds, seeds s, s + 1, …, s + count − 1 (evolve
// --terrain-seeds); the others once. Throws Error naming `what` when none is rough.
std::vector<Terrain> drawTerrainSeeds(const std::vector<Terrain>& terrains, unsigned count, const std::string& what);
// The spec that parses back to `terrain` (a heightmap names its file).
std::string terrainSpec(const Terrain& terrain);
// The kind's name: "flat", "slope", …
std::string terrainKindName(TerrainKind kind);

// A height field as MuJoCo takes it: samples on a grid centred at (centreX, centreY), rows along y
// (row 0 at −halfY), columns along x, scaled so that the lowest sample is 0 and the highest 1; the
// ground's height at a sample is bottom + data · elevation.
struct HeightField {
  double centreX = 0, centreY = 0, halfX = 0, halfY = 0;
  double bottom = 0, elevation = 0;
  int rows = 0, columns = 0;
  std::vector<float> data;
  // MuJoCo's custom binary hfield file: int32 rows, int32 columns, float32 data.
  std::string binaryFile() const;
  // The highest ground over the rectangle (m), a cell's margin included.
  double highestIn(double xMin, double xMax, double yMin, double yMax) const;
  double heightAt(int row, int column) const {
    return bottom + data[static_cast<size_t>(row * columns + column)] * elevation;
  }
};

// The field of a rough or heightmap terrain.
HeightField heightFieldOf(const Terrain& terrain);
bool usesHeightField(const Terrain& terrain);

// A piece of a staircase: a box on the floor from z = 0 up to `top`.
struct StepBox {
  double centreX = 0, centreY = 0, halfX = 0, halfY = 0, top = 0;
};
// The steps of a steps terrain: square terraces around the start, each a step's depth wide and a
// step higher than the one inside it, so that a gait climbs whichever way it walks (the thesis'
// robots walk wherever their gait takes them). 2 m of them, then a 1 m landing; four boxes a
// terrace (a height field cannot hold a vertical riser). The first riser is one step's depth
// beyond `reach`, the farthest the robot's boxes reach from the start along x or y. Empty for
// other terrains.
std::vector<StepBox> stairOf(const Terrain& terrain, double reach);

// The slope's rotation (flat → world) as a row-major 3×3 matrix; identity for other terrains.
std::array<std::array<double, 3>, 3> slopeRotation(const Terrain& terrain);

}  // namespace hormodular
