// SPDX-License-Identifier: GPL-3.0-or-later
// The ground a robot walks on (--terrain, docs/spec.md §6.7): a value, parsed once from its spec,
// so a run never re-reads a heightmap file. Its kind (a TerrainKind, registered by name) says what
// the ground is; the MJCF generator turns that into MuJoCo's floor: a plane (flat, slope), a
// height field (rough, heightmap) or boxes on the floor (steps), always the geom "floor".
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/numbers.hpp"
#include "hormodular/registry.hpp"

namespace hormodular {

class TerrainKind;

// A ground: its kind by name, the kind's numbers in the order of its form, and what a kind reads
// from a file (a heightmap's heights). A value: parsed once, compared and checkpointed whole.
struct Terrain {
  std::string kind = "flat";
  std::vector<double> numbers;  // the kind's parameters (TerrainKind::parameters()), all present
  // heightmap: the user's ground, heights in [0, 1] by row (row 0 is the +y edge, as a map is read)
  // and column (along +x).
  std::string file;
  int rows = 0, columns = 0;
  std::vector<double> heights;
  std::optional<double> friction;  // the ground's own sliding friction; nullopt: the settings' friction

  bool flat() const { return kind == "flat" && !friction; }
  const TerrainKind& definition() const;  // its registered kind (throws Error for an unknown one)
  double number(size_t index) const { return numbers.at(index); }
  bool operator==(const Terrain&) const = default;
};

// A number of a terrain's spec: "slope" in "slope:DEG[:AZIMUTH_DEG]".
using TerrainParameter = SpecParameter;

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
// Heights (m) on a grid of rows along y (row 0 at −halfY) and columns along x, centred at the
// start, as MuJoCo's height field: the lowest at 0, the highest at 1 (a plateau at its height).
HeightField heightFieldFromMetres(std::vector<double> metres, int rows, int columns, double halfX, double halfY);

// A box on the floor from z = 0 up to `top` (a terrace of a staircase, an obstacle).
struct StepBox {
  double centreX = 0, centreY = 0, halfX = 0, halfY = 0, top = 0;
};

// A kind of ground (--terrain KIND:…, docs/terrain.md): its name, one-line help, its form and an
// example (parsed when it is registered), its numbers, and the ground it makes in MuJoCo — a plane
// turned by rotation(), or a height field, with boxes on the floor. A new kind is one class and
// one registerTerrainKind() (docs/architecture.md "Registries").
class TerrainKind {
 public:
  virtual ~TerrainKind() = default;
  virtual std::string name() const = 0;
  virtual std::string help() const = 0;
  virtual std::string form() const = 0;     // "slope:DEG[:AZIMUTH_DEG]"
  virtual std::string example() const = 0;  // "slope:10"
  virtual std::vector<TerrainParameter> parameters() const { return {}; }
  // The fields after the kind's name into terrain.numbers (and its file). The default reads
  // parameters() in order; `what` names the flag or file in errors.
  virtual void parse(const std::vector<std::string>& fields, const std::string& spec, const std::string& what,
                     Terrain& terrain) const;
  // The spec's fields after the name, ":"-joined (default: the numbers, trailing defaults left out).
  virtual std::string fieldsText(const Terrain& terrain) const;
  // The number that is a seed (evolve --terrain-seeds draws grounds s, s + 1, …), if any.
  virtual std::optional<size_t> seedParameter() const { return std::nullopt; }
  // The ground: a plane turned by this row-major rotation (flat → world), …
  virtual std::array<std::array<double, 3>, 3> rotation(const Terrain&) const {
    return {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  }
  // … or a height field, …
  virtual std::optional<HeightField> heightField(const Terrain&) const { return std::nullopt; }
  // … with boxes on the floor; `reach`: the farthest the robot's boxes reach from the start along x or y.
  virtual std::vector<StepBox> boxes(const Terrain&, double reach) const {
    (void)reach;
    return {};
  }
};

using TerrainKindRegistry = Registry<TerrainKind>;
const TerrainKindRegistry& terrainKinds();
// Refuses a name given twice, and a kind whose example() does not parse.
void registerTerrainKind(std::shared_ptr<const TerrainKind> kind);
// "flat, heightmap:FILE:SIZE_X_M:SIZE_Y_M:MAX_HEIGHT_M, …": every kind's form, for --help.
std::string terrainFormsText();

// Parses a terrain spec (docs/spec.md §6.7): KIND[:FIELDS] of a registered kind — flat,
// slope:DEG[:AZIMUTH_DEG], rough:AMPLITUDE_M:WAVELENGTH_M[:SEED], steps:HEIGHT_M:DEPTH_M,
// heightmap:FILE:SIZE_X_M:SIZE_Y_M:MAX_HEIGHT_M (a CSV of heights in [0, 1] or a grey PNG of 1–16
// bits, read exactly), or a plugin's — optionally followed by ",friction=F". Reads a heightmap's
// file now. Throws Error naming `what` (the flag), or the file and line, for anything out of range.
Terrain parseTerrain(const std::string& spec, const std::string& what = "--terrain");
// Each terrain of `terrains` whose kind has a seed (rough) as `count` grounds, seeds s, s + 1, …,
// s + count − 1 (evolve --terrain-seeds); the others once. Throws Error naming `what` when none has.
std::vector<Terrain> drawTerrainSeeds(const std::vector<Terrain>& terrains, unsigned count, const std::string& what);
// The spec that parses back to `terrain` (a heightmap names its file).
std::string terrainSpec(const Terrain& terrain);

// The field of a terrain with one (rough, heightmap); throws Error for another.
HeightField heightFieldOf(const Terrain& terrain);
// The boxes on the floor of a terrain (a steps terrain's terraces; empty for most kinds).
std::vector<StepBox> stairOf(const Terrain& terrain, double reach);
// The plane's rotation (flat → world) as a row-major 3×3 matrix; identity but on a slope.
std::array<std::array<double, 3>, 3> slopeRotation(const Terrain& terrain);

}  // namespace hormodular
