// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/sim/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "hormodular/error.hpp"
#include "hormodular/numbers.hpp"
#include "sim/terrain_kinds.hpp"

namespace hormodular {

namespace {

constexpr double kThinRange = 1e-12;  // m: a field flatter than this is a plateau

double number(const std::string& token, const NumberRule& rule, const std::string& what, const std::string& name) {
  if (token.empty()) throw Error(what + ": the " + name + " is missing (expected " + rule.describe() + ")");
  if (const std::string problem = numberProblem(token, rule); !problem.empty())
    throw Error(what + ": the " + name + " " + problem);
  return *parseNumber(token);
}

TerrainKindRegistry& registry() {
  static TerrainKindRegistry kinds("terrain kind", builtInTerrainKinds(), [](const TerrainKind& kind) {
    if (kind.example().empty()) return;
    Terrain t;
    try {
      t.kind = kind.name();
      kind.parse(splitSpec(kind.example().substr(std::min(kind.example().size(), kind.name().size() + 1)), ':'),
                 kind.example(), "its example", t);
    } catch (const Error& e) {
      throw Error("registering the terrain kind \"" + kind.name() + "\": its example \"" + kind.example() +
                  "\" does not parse: " + e.what());
    }
  });
  return kinds;
}

// Scales heights (m, row 0 at −y) into MuJoCo's [0, 1] with the lowest at 0 and the highest at 1
// (MuJoCo renormalises a file's data by its maximum; these are already normalised). A plateau is
// all ones over a millimetre of elevation, so its top is at its height.
}  // namespace

HeightField heightFieldFromMetres(std::vector<double> metres, int rows, int columns, double halfX, double halfY) {
  HeightField f;
  f.rows = rows;
  f.columns = columns;
  f.halfX = halfX;
  f.halfY = halfY;
  const auto [lo, hi] = std::minmax_element(metres.begin(), metres.end());
  const double low = *lo, high = *hi;
  f.data.reserve(metres.size());
  if (high - low < kThinRange) {
    f.elevation = 0.001;
    f.bottom = high - f.elevation;
    f.data.assign(metres.size(), 1.0f);
    return f;
  }
  f.elevation = high - low;
  f.bottom = low;
  for (double h : metres) f.data.push_back(static_cast<float>((h - low) / (high - low)));
  return f;
}

const TerrainKindRegistry& terrainKinds() {
  return registry();
}

void registerTerrainKind(std::shared_ptr<const TerrainKind> kind) {
  registry().add(std::move(kind));
}

std::string terrainFormsText() {
  std::vector<std::string> forms;
  for (const auto& kind : terrainKinds().entries()) forms.push_back(kind->form());
  return namesInWords(forms);
}

const TerrainKind& Terrain::definition() const {
  return *terrainKinds().get(kind, "a terrain");
}

void TerrainKind::parse(const std::vector<std::string>& fields, const std::string& spec, const std::string& what,
                        Terrain& t) const {
  t.numbers = parseSpecNumbers(fields, parameters(), spec, form(), what);
}

std::string TerrainKind::fieldsText(const Terrain& t) const {
  return specNumbersText(t.numbers, parameters());
}

Terrain parseTerrain(const std::string& spec, const std::string& what) {
  Terrain t;
  std::string body = spec;
  if (const auto comma = spec.rfind(','); comma != std::string::npos) {
    const std::string option = spec.substr(comma + 1);
    body = spec.substr(0, comma);
    if (!option.starts_with("friction="))
      throw Error(what + ": \"" + option + "\" after the comma: the only option is friction=F (\"" + spec + "\")");
    t.friction = number(option.substr(9), NumberRule::between(0, 10), what, "ground's friction");
  }
  auto fields = splitSpec(body, ':');
  if (fields.empty() || fields[0].empty())
    throw Error(what + ": an empty terrain (kinds: " + terrainKinds().namesText() + ")");
  const auto kind = terrainKinds().find(fields[0]);
  if (!kind) throw Error(what + ": unknown terrain \"" + fields[0] + "\" (kinds: " + terrainKinds().namesText() + ")");
  t.kind = fields[0];
  fields.erase(fields.begin());
  kind->parse(fields, spec, what, t);
  return t;
}

std::vector<Terrain> drawTerrainSeeds(const std::vector<Terrain>& terrains, unsigned count, const std::string& what) {
  std::vector<Terrain> drawn;
  bool seeded = false;
  for (const Terrain& t : terrains) {
    const auto seed = t.definition().seedParameter();
    seeded = seeded || seed.has_value();
    for (unsigned k = 0; k < (seed ? count : 1u); ++k) {
      drawn.push_back(t);
      if (seed) drawn.back().numbers.at(*seed) = t.numbers.at(*seed) + k;
    }
  }
  if (!seeded) throw Error(what + ": draws grounds of a rough terrain; give a rough terrain too");
  return drawn;
}

std::string terrainSpec(const Terrain& t) {
  std::string spec = t.kind;
  if (const std::string fields = t.definition().fieldsText(t); !fields.empty()) spec += ":" + fields;
  if (t.friction) spec += ",friction=" + formatNumber(*t.friction);
  return spec;
}

HeightField heightFieldOf(const Terrain& t) {
  if (auto field = t.definition().heightField(t)) return *std::move(field);
  throw Error("a " + t.kind + " terrain has no height field");
}

std::vector<StepBox> stairOf(const Terrain& t, double reach) {
  return t.definition().boxes(t, reach);
}

std::array<std::array<double, 3>, 3> slopeRotation(const Terrain& t) {
  return t.definition().rotation(t);
}

std::string HeightField::binaryFile() const {
  std::string bytes(8 + 4 * data.size(), '\0');
  const std::int32_t header[2] = {rows, columns};
  std::memcpy(bytes.data(), header, 8);
  std::memcpy(bytes.data() + 8, data.data(), 4 * data.size());
  return bytes;
}

double HeightField::highestIn(double xMin, double xMax, double yMin, double yMax) const {
  const double dx = 2 * halfX / (columns - 1), dy = 2 * halfY / (rows - 1);
  auto index = [](double v, double origin, double step, int count, bool up) {
    const double i = (v - origin) / step;
    return std::clamp(static_cast<int>(up ? std::ceil(i) + 1 : std::floor(i) - 1), 0, count - 1);
  };
  const double x0 = centreX - halfX, y0 = centreY - halfY;
  double highest = -std::numeric_limits<double>::infinity();
  for (int r = index(yMin, y0, dy, rows, false); r <= index(yMax, y0, dy, rows, true); ++r)
    for (int c = index(xMin, x0, dx, columns, false); c <= index(xMax, x0, dx, columns, true); ++c)
      highest = std::max(highest, heightAt(r, c));
  return highest;
}

}  // namespace hormodular
