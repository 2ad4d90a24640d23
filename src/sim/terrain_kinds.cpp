// SPDX-License-Identifier: GPL-3.0-or-later
// The built-in terrain kinds (docs/terrain.md): each one class, registered in
// builtInTerrainKinds().
#include "sim/terrain_kinds.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hormodular/error.hpp"
#include "hormodular/portable_random.hpp"

namespace hormodular {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
// How far generated grounds reach from the start in every direction (m): 10 m is 70 s of the
// fastest gait in the README; past the edge the ground is a plane under the field's lowest point.
constexpr double kGeneratedHalfExtent = 10.0;
constexpr double kStairLength = 2.0;   // m of terraces around the robot
constexpr double kLandingDepth = 1.0;  // m, the last terrace
constexpr int kMaxTerraces = 50;
// MuJoCo 2.2.2 collides a box with a height field one triangular prism at a time, one contact per
// prism: a box over one coarse cell rests on a single point and rocks. Cells well under a box
// (5.5 cm) keep several contacts under it; finer ones cost more (measured: BENCH terrain).
constexpr double kFieldSpacing = 0.05;  // m, at most
constexpr int kMaxFieldSamples = 1001;  // per side

// Smooth value noise: uniform values in [−1, 1] on a lattice of the wavelength's spacing,
// blended with smoothstep weights (so never beyond the lattice's values), times the amplitude.
class ValueNoise {
 public:
  ValueNoise(double wavelength, double halfExtent, std::uint64_t seed)
      : spacing_(wavelength), cells_(static_cast<int>(std::ceil(halfExtent / wavelength)) + 2) {
    PortableRandom random(seed);
    const int n = 2 * cells_ + 1;
    values_.resize(static_cast<size_t>(n) * static_cast<size_t>(n));
    for (double& v : values_) v = 2.0 * static_cast<double>(random.next() >> 11) * 0x1.0p-53 - 1.0;
  }
  double at(double x, double y) const {
    const double u = x / spacing_ + cells_, v = y / spacing_ + cells_;
    const int i = static_cast<int>(std::floor(u)), j = static_cast<int>(std::floor(v));
    const double fu = smooth(u - i), fv = smooth(v - j);
    const double a = value(i, j), b = value(i + 1, j), c = value(i, j + 1), d = value(i + 1, j + 1);
    return (a * (1 - fu) + b * fu) * (1 - fv) + (c * (1 - fu) + d * fu) * fv;
  }

 private:
  static double smooth(double f) { return f * f * (3 - 2 * f); }
  double value(int i, int j) const {
    const int n = 2 * cells_ + 1;
    return values_[static_cast<size_t>(std::clamp(j, 0, n - 1) * n + std::clamp(i, 0, n - 1))];
  }
  double spacing_;
  int cells_;
  std::vector<double> values_;
};

class Flat final : public TerrainKind {
 public:
  std::string name() const override { return "flat"; }
  std::string help() const override { return "the level floor (the default)"; }
  std::string form() const override { return "flat"; }
  std::string example() const override { return "flat"; }
};

class Slope final : public TerrainKind {
 public:
  std::string name() const override { return "slope"; }
  std::string help() const override { return "a plane tilted by DEG, rising towards AZIMUTH_DEG from +x"; }
  std::string form() const override { return "slope:DEG[:AZIMUTH_DEG]"; }
  std::string example() const override { return "slope:10:90"; }
  std::vector<TerrainParameter> parameters() const override {
    return {{"slope", NumberRule::between(0, 45, "°"), std::nullopt},
            {"azimuth", NumberRule::between(-360, 360, "°"), 0.0}};
  }
  std::array<std::array<double, 3>, 3> rotation(const Terrain& t) const override {
    // A turn by the slope about the horizontal axis (sin a, −cos a, 0): +x along the azimuth rises.
    std::array<std::array<double, 3>, 3> r{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
    // A turn by the slope about the horizontal axis (sin a, −cos a, 0): +x along the azimuth rises.
    const double a = t.number(1) * kDegToRad, s = t.number(0) * kDegToRad;
    const std::array<double, 3> u{std::sin(a), -std::cos(a), 0};
    const double c = std::cos(s), sn = std::sin(s);
    for (size_t i = 0; i < 3; ++i)
      for (size_t j = 0; j < 3; ++j) {
        const double cross = (i == 0 && j == 1)   ? -u[2]
                             : (i == 0 && j == 2) ? u[1]
                             : (i == 1 && j == 0) ? u[2]
                             : (i == 1 && j == 2) ? -u[0]
                             : (i == 2 && j == 0) ? -u[1]
                             : (i == 2 && j == 1) ? u[0]
                                                  : 0.0;
        r[i][j] = (i == j ? c : 0.0) + sn * cross + (1 - c) * u[i] * u[j];
      }
    return r;
  }
};

class Rough final : public TerrainKind {
 public:
  std::string name() const override { return "rough"; }
  std::string help() const override {
    return "smooth random bumps within ±AMPLITUDE_M, WAVELENGTH_M apart, drawn from SEED (a height field)";
  }
  std::string form() const override { return "rough:AMPLITUDE_M:WAVELENGTH_M[:SEED]"; }
  std::string example() const override { return "rough:0.02:0.25:7"; }
  std::vector<TerrainParameter> parameters() const override {
    return {{"amplitude", NumberRule::positive(0.5, " m"), std::nullopt},
            {"wavelength", {0.02, 10, false, false, " m"}, std::nullopt},
            {"seed", NumberRule::wholeBetween(0, 4294967295.0), 1.0, true}};
  }
  std::optional<size_t> seedParameter() const override { return 2; }
  std::optional<HeightField> heightField(const Terrain& t) const override {
    const double amplitude = t.number(0), wavelength = t.number(1);
    const auto seed = static_cast<std::uint64_t>(t.number(2));
    const double half = kGeneratedHalfExtent;
    const double spacing = std::min(wavelength / 5, kFieldSpacing);
    const int samples = std::min(2 * static_cast<int>(std::ceil(half / spacing)) + 1, kMaxFieldSamples);
    const ValueNoise noise(wavelength, half, seed);
    std::vector<double> metres;
    metres.reserve(static_cast<size_t>(samples) * static_cast<size_t>(samples));
    for (int r = 0; r < samples; ++r)
      for (int c = 0; c < samples; ++c) {
        const double x = -half + 2 * half * c / (samples - 1), y = -half + 2 * half * r / (samples - 1);
        metres.push_back(amplitude * noise.at(x, y));
      }
    return heightFieldFromMetres(std::move(metres), samples, samples, half, half);
  }
};

class Steps final : public TerrainKind {
 public:
  std::string name() const override { return "steps"; }
  std::string help() const override {
    return "square terraces around the start, each HEIGHT_M higher and DEPTH_M deeper than the one inside it";
  }
  std::string form() const override { return "steps:HEIGHT_M:DEPTH_M"; }
  std::string example() const override { return "steps:0.01:0.3"; }
  std::vector<TerrainParameter> parameters() const override {
    return {{"step height", NumberRule::positive(0.5, " m"), std::nullopt},
            {"step depth", {0.01, 10, false, false, " m"}, std::nullopt}};
  }
  // Each terrace a step's depth wide and a step higher than the one inside it, so that a gait
  // climbs whichever way it walks (the thesis' robots walk wherever their gait takes them). 2 m of
  // them, then a 1 m landing; four boxes a terrace (a height field cannot hold a vertical riser).
  // The first riser is one step's depth beyond `reach`.
  std::vector<StepBox> boxes(const Terrain& t, double reach) const override {
    const double height = t.number(0), depth = t.number(1);
    std::vector<StepBox> stair;
    const int terraces = std::clamp(static_cast<int>(std::ceil(kStairLength / depth)), 1, kMaxTerraces);
    for (int k = 1; k <= terraces; ++k) {
      const double inner = reach + k * depth;
      const double width = k == terraces ? kLandingDepth : depth, outer = inner + width;
      const double top = k * height, middle = (inner + outer) / 2;
      stair.push_back({0, middle, outer, width / 2, top});
      stair.push_back({0, -middle, outer, width / 2, top});
      stair.push_back({middle, 0, width / 2, inner, top});
      stair.push_back({-middle, 0, width / 2, inner, top});
    }
    return stair;
  }
};

class Heightmap final : public TerrainKind {
 public:
  std::string name() const override { return "heightmap"; }
  std::string help() const override {
    return "your ground: a CSV of heights in [0, 1] or a grey PNG, SIZE_X_M × SIZE_Y_M around the start, "
           "scaled to MAX_HEIGHT_M";
  }
  std::string form() const override { return "heightmap:FILE:SIZE_X_M:SIZE_Y_M:MAX_HEIGHT_M"; }
  std::string example() const override { return ""; }  // needs a file
  std::vector<TerrainParameter> parameters() const override {
    return {{"heightmap's size along x", NumberRule::positive(100, " m"), std::nullopt},
            {"heightmap's size along y", NumberRule::positive(100, " m"), std::nullopt},
            {"heightmap's highest height", NumberRule::positive(10, " m"), std::nullopt}};
  }
  void parse(const std::vector<std::string>& fields, const std::string& spec, const std::string& what,
             Terrain& t) const override {
    if (fields.size() < 4) throw Error(what + ": \"" + spec + "\" is not of the form " + form());
    const size_t n = fields.size();
    TerrainKind::parse({fields.end() - 3, fields.end()}, spec, what, t);
    for (size_t k = 0; k + 3 < n; ++k) t.file += (k > 0 ? ":" : "") + fields[k];
    if (t.file.empty()) throw Error(what + ": the heightmap has no file (\"" + spec + "\")");
    readHeightmapFile(t, what);
  }
  std::string fieldsText(const Terrain& t) const override {
    return t.file + ":" + formatNumber(t.number(0)) + ":" + formatNumber(t.number(1)) + ":" + formatNumber(t.number(2));
  }
  // The map bilinearly resampled to cells of at most kFieldSpacing (its own samples kept when finer).
  std::optional<HeightField> heightField(const Terrain& t) const override {
    const double sizeX = t.number(0), sizeY = t.number(1), maxHeight = t.number(2);
    auto samplesAlong = [](double size, int given) {
      return std::clamp(static_cast<int>(std::ceil(size / kFieldSpacing)) + 1, given,
                        std::max(given, kMaxFieldSamples));
    };
    const int columns = samplesAlong(sizeX, t.columns), rows = samplesAlong(sizeY, t.rows);
    auto mapAt = [&](int row, int column) { return t.heights[static_cast<size_t>(row * t.columns + column)]; };
    std::vector<double> metres;
    metres.reserve(static_cast<size_t>(rows) * static_cast<size_t>(columns));
    for (int r = 0; r < rows; ++r) {
      // The map's first row is its +y edge; the field's first row its −y edge.
      const double v = (t.rows - 1) * (1.0 - static_cast<double>(r) / (rows - 1));
      const int r0 = std::min(static_cast<int>(v), t.rows - 2);
      const double fv = v - r0;
      for (int c = 0; c < columns; ++c) {
        const double u = (t.columns - 1) * static_cast<double>(c) / (columns - 1);
        const int c0 = std::min(static_cast<int>(u), t.columns - 2);
        const double fu = u - c0;
        const double h = (mapAt(r0, c0) * (1 - fu) + mapAt(r0, c0 + 1) * fu) * (1 - fv) +
                         (mapAt(r0 + 1, c0) * (1 - fu) + mapAt(r0 + 1, c0 + 1) * fu) * fv;
        metres.push_back(maxHeight * h);
      }
    }
    return heightFieldFromMetres(std::move(metres), rows, columns, sizeX / 2, sizeY / 2);
  }
};

}  // namespace

std::vector<std::shared_ptr<const TerrainKind>> builtInTerrainKinds() {
  return {std::make_shared<Flat>(), std::make_shared<Slope>(), std::make_shared<Rough>(), std::make_shared<Steps>(),
          std::make_shared<Heightmap>()};
}

}  // namespace hormodular
