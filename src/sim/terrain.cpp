// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/sim/terrain.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <sstream>

#include "hormodular/error.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"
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
constexpr double kThinRange = 1e-12;  // m: a field flatter than this is a plateau
// MuJoCo 2.2.2 collides a box with a height field one triangular prism at a time, one contact per
// prism: a box over one coarse cell rests on a single point and rocks. Cells well under a box
// (5.5 cm) keep several contacts under it; finer ones cost more (measured: BENCH terrain).
constexpr double kFieldSpacing = 0.05;        // m, at most
constexpr int kMaxFieldSamples = 1001;        // per side
constexpr unsigned kMaxHeightmapSide = 4096;  // pixels or cells a side: 16 million heights

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

double number(const std::string& token, const NumberRule& rule, const std::string& what, const std::string& name) {
  if (token.empty()) throw Error(what + ": the " + name + " is missing (expected " + rule.describe() + ")");
  if (const std::string problem = numberProblem(token, rule); !problem.empty())
    throw Error(what + ": the " + name + " " + problem);
  return *parseNumber(token);
}

// Heights in [0, 1] from a CSV: one row of the map per line, cells separated by commas.
void readCsvHeights(Terrain& t) {
  const std::string text = readTextFile(t.file);
  std::istringstream in(text);
  std::string line;
  int lineNumber = 0;
  while (std::getline(in, line)) {
    ++lineNumber;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) {
      if (t.rows == 0 || in.peek() != EOF)
        throw Error({t.file, lineNumber}, "a blank line: every row needs its heights");
      continue;
    }
    const auto cells = split(line, ',');
    if (t.rows > 0 && static_cast<int>(cells.size()) != t.columns)
      throw Error({t.file, lineNumber}, "a ragged row: " + std::to_string(cells.size()) + " cells where row 1 has " +
                                            std::to_string(t.columns));
    for (size_t c = 0; c < cells.size(); ++c) {
      std::string cell = cells[c];
      cell.erase(0, cell.find_first_not_of(" \t"));
      cell.erase(cell.find_last_not_of(" \t") + 1);
      if (cell.empty()) throw Error({t.file, lineNumber}, "cell " + std::to_string(c + 1) + " is blank");
      if (const std::string problem = numberProblem(cell, NumberRule::between(0, 1)); !problem.empty())
        throw Error({t.file, lineNumber}, "cell " + std::to_string(c + 1) + ": the height " + problem);
      t.heights.push_back(*parseNumber(cell));
    }
    t.columns = static_cast<int>(cells.size());
    if (++t.rows > static_cast<int>(kMaxHeightmapSide) || t.columns > static_cast<int>(kMaxHeightmapSide))
      throw Error({t.file, lineNumber},
                  "a heightmap has at most " + std::to_string(kMaxHeightmapSide) + " rows and columns");
  }
}

// libpng reports errors through a callback that must not return; it jumps back to png_read_heights'
// setjmp with the message kept here. The bytes are read from memory, so nothing blocks.
struct PngReading {
  const std::string* bytes = nullptr;
  size_t offset = 0;
  char message[200] = {};
};

[[noreturn]] void pngFailed(png_structp png, png_const_charp message) {
  auto* reading = static_cast<PngReading*>(png_get_error_ptr(png));
  std::snprintf(reading->message, sizeof reading->message, "%s", message);
  png_longjmp(png, 1);
}

void pngWarning(png_structp, png_const_charp) {}

void pngReadBytes(png_structp png, png_bytep out, size_t count) {
  auto* reading = static_cast<PngReading*>(png_get_io_ptr(png));
  if (reading->bytes->size() - reading->offset < count) png_error(png, "the file ends inside the image");
  std::memcpy(out, reading->bytes->data() + reading->offset, count);
  reading->offset += count;
}

// The grey samples of a PNG exactly as stored, as heights in [0, 1]: sample / (2^depth − 1), for bit
// depths 1 to 16. No gamma or colour-space conversion (libpng's simplified API turns 16-bit grey into
// 8-bit sRGB, a non-linear curve). Colour, palette and transparent images are refused: their
// brightness is not one height.
struct PngGrey {
  png_uint_32 width = 0, height = 0;
  int bitDepth = 0;
  std::vector<png_byte> rows;  // 1 byte a sample up to 8 bits (expanded), 2 big-endian bytes at 16
};

std::string readPngGrey(const std::string& bytes, PngGrey& grey) {
  PngReading reading;
  reading.bytes = &bytes;
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0)
    return "not a readable PNG: no PNG signature";
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &reading, pngFailed, pngWarning);
  if (png == nullptr) return "not a readable PNG: libpng could not start";
  png_infop info = png_create_info_struct(png);
  std::vector<png_bytep> rowPointers;
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return std::string("not a readable PNG: ") + reading.message;
  }
  png_set_read_fn(png, &reading, pngReadBytes);
  png_read_info(png, info);
  const int colourType = png_get_color_type(png, info);
  std::string refusal;
  if (colourType & PNG_COLOR_MASK_COLOR)
    refusal = (colourType & PNG_COLOR_MASK_PALETTE)
                  ? "a palette PNG: a heightmap is a grey image (its brightness is the height)"
                  : "a colour PNG: a heightmap is a grey image (its brightness is the height)";
  else if ((colourType & PNG_COLOR_MASK_ALPHA) || png_get_valid(png, info, PNG_INFO_tRNS))
    refusal = "a PNG with transparency: a heightmap is a grey image without an alpha channel";
  if (!refusal.empty()) {
    png_destroy_read_struct(&png, &info, nullptr);
    return refusal;
  }
  grey.width = png_get_image_width(png, info);
  grey.height = png_get_image_height(png, info);
  if (grey.width > kMaxHeightmapSide || grey.height > kMaxHeightmapSide) {
    png_destroy_read_struct(&png, &info, nullptr);
    return "a PNG of " + std::to_string(grey.width) + " × " + std::to_string(grey.height) +
           " pixels: a heightmap has at most " + std::to_string(kMaxHeightmapSide) + " a side";
  }
  grey.bitDepth = png_get_bit_depth(png, info);
  if (grey.bitDepth < 8) png_set_expand_gray_1_2_4_to_8(png);  // scales to 0..255: exact for 1, 2, 4 bits
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const size_t rowBytes = png_get_rowbytes(png, info);
  grey.rows.assign(rowBytes * grey.height, 0);
  for (png_uint_32 r = 0; r < grey.height; ++r) rowPointers.push_back(grey.rows.data() + r * rowBytes);
  png_read_image(png, rowPointers.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return "";
}

void readPngHeights(Terrain& t) {
  const std::string bytes = readFileBytes(t.file);
  PngGrey grey;
  if (const std::string problem = readPngGrey(bytes, grey); !problem.empty()) throw Error({t.file, 0}, problem);
  if (grey.width == 0 || grey.height == 0) throw Error({t.file, 0}, "an empty PNG (0 × 0)");
  t.rows = static_cast<int>(grey.height);
  t.columns = static_cast<int>(grey.width);
  t.heights.reserve(static_cast<size_t>(grey.width) * grey.height);
  if (grey.bitDepth == 16)
    for (size_t i = 0; i + 1 < grey.rows.size(); i += 2)
      t.heights.push_back((grey.rows[i] * 256 + grey.rows[i + 1]) / 65535.0);
  else
    for (png_byte p : grey.rows) t.heights.push_back(p / 255.0);
}

void readHeightmap(Terrain& t, const std::string& what) {
  std::string extension = std::filesystem::path(t.file).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (extension == ".png")
    readPngHeights(t);
  else if (extension == ".csv")
    readCsvHeights(t);
  else
    throw Error(what + ": the heightmap " + t.file + " must be a .csv of heights or a grey .png");
  if (t.rows < 2 || t.columns < 2)
    throw Error({t.file, 0}, "a heightmap needs at least 2 × 2 heights, this one has " + std::to_string(t.rows) +
                                 " × " + std::to_string(t.columns));
}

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

// Scales heights (m, row 0 at −y) into MuJoCo's [0, 1] with the lowest at 0 and the highest at 1
// (MuJoCo renormalises a file's data by its maximum; these are already normalised). A plateau is
// all ones over a millimetre of elevation, so its top is at its height.
HeightField fieldOf(std::vector<double> metres, int rows, int columns, double halfX, double halfY) {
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

}  // namespace

std::string terrainKindName(TerrainKind kind) {
  switch (kind) {
    case TerrainKind::Flat:
      return "flat";
    case TerrainKind::Slope:
      return "slope";
    case TerrainKind::Rough:
      return "rough";
    case TerrainKind::Steps:
      return "steps";
    case TerrainKind::Heightmap:
      return "heightmap";
  }
  return "flat";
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
  auto fields = split(body, ':');
  if (fields.empty() || fields[0].empty())
    throw Error(what + ": an empty terrain (kinds: flat, slope, rough, steps, heightmap)");
  const std::string kind = fields[0];
  auto expect = [&](size_t low, size_t high, const std::string& form) {
    if (fields.size() - 1 < low || fields.size() - 1 > high)
      throw Error(what + ": \"" + spec + "\" is not of the form " + form);
  };
  if (kind == "flat") {
    expect(0, 0, "flat");
  } else if (kind == "slope") {
    expect(1, 2, "slope:DEG[:AZIMUTH_DEG]");
    t.kind = TerrainKind::Slope;
    t.slopeDeg = number(fields[1], NumberRule::between(0, 45, "°"), what, "slope");
    if (fields.size() > 2) t.azimuthDeg = number(fields[2], NumberRule::between(-360, 360, "°"), what, "azimuth");
  } else if (kind == "rough") {
    expect(2, 3, "rough:AMPLITUDE_M:WAVELENGTH_M[:SEED]");
    t.kind = TerrainKind::Rough;
    t.amplitude = number(fields[1], NumberRule::positive(0.5, " m"), what, "amplitude");
    t.wavelength = number(fields[2], {0.02, 10, false, false, " m"}, what, "wavelength");
    if (fields.size() > 3)
      t.seed = static_cast<std::uint64_t>(number(fields[3], NumberRule::wholeBetween(0, 4294967295.0), what, "seed"));
  } else if (kind == "steps") {
    expect(2, 2, "steps:HEIGHT_M:DEPTH_M");
    t.kind = TerrainKind::Steps;
    t.stepHeight = number(fields[1], NumberRule::positive(0.5, " m"), what, "step height");
    t.stepDepth = number(fields[2], {0.01, 10, false, false, " m"}, what, "step depth");
  } else if (kind == "heightmap") {
    if (fields.size() < 5)
      throw Error(what + ": \"" + spec + "\" is not of the form heightmap:FILE:SIZE_X_M:SIZE_Y_M:MAX_HEIGHT_M");
    t.kind = TerrainKind::Heightmap;
    const size_t n = fields.size();
    t.sizeX = number(fields[n - 3], NumberRule::positive(100, " m"), what, "heightmap's size along x");
    t.sizeY = number(fields[n - 2], NumberRule::positive(100, " m"), what, "heightmap's size along y");
    t.maxHeight = number(fields[n - 1], NumberRule::positive(10, " m"), what, "heightmap's highest height");
    for (size_t k = 1; k + 3 < n; ++k) t.file += (k > 1 ? ":" : "") + fields[k];
    if (t.file.empty()) throw Error(what + ": the heightmap has no file (\"" + spec + "\")");
    readHeightmap(t, what);
  } else {
    throw Error(what + ": unknown terrain \"" + kind + "\" (kinds: flat, slope, rough, steps, heightmap)");
  }
  return t;
}

std::vector<Terrain> drawTerrainSeeds(const std::vector<Terrain>& terrains, unsigned count, const std::string& what) {
  std::vector<Terrain> drawn;
  bool rough = false;
  for (const Terrain& t : terrains) {
    rough = rough || t.kind == TerrainKind::Rough;
    for (unsigned k = 0; k < (t.kind == TerrainKind::Rough ? count : 1u); ++k) {
      drawn.push_back(t);
      drawn.back().seed = t.seed + k;
    }
  }
  if (!rough) throw Error(what + ": draws grounds of a rough terrain; give a rough terrain too");
  return drawn;
}

std::string terrainSpec(const Terrain& t) {
  std::string spec = terrainKindName(t.kind);
  switch (t.kind) {
    case TerrainKind::Flat:
      break;
    case TerrainKind::Slope:
      spec += ":" + formatNumber(t.slopeDeg);
      if (t.azimuthDeg != 0) spec += ":" + formatNumber(t.azimuthDeg);
      break;
    case TerrainKind::Rough:
      spec += ":" + formatNumber(t.amplitude) + ":" + formatNumber(t.wavelength) + ":" + std::to_string(t.seed);
      break;
    case TerrainKind::Steps:
      spec += ":" + formatNumber(t.stepHeight) + ":" + formatNumber(t.stepDepth);
      break;
    case TerrainKind::Heightmap:
      spec +=
          ":" + t.file + ":" + formatNumber(t.sizeX) + ":" + formatNumber(t.sizeY) + ":" + formatNumber(t.maxHeight);
      break;
  }
  if (t.friction) spec += ",friction=" + formatNumber(*t.friction);
  return spec;
}

bool usesHeightField(const Terrain& t) {
  return t.kind == TerrainKind::Rough || t.kind == TerrainKind::Heightmap;
}

std::vector<StepBox> stairOf(const Terrain& t, double reach) {
  std::vector<StepBox> stair;
  if (t.kind != TerrainKind::Steps) return stair;
  const int terraces = std::clamp(static_cast<int>(std::ceil(kStairLength / t.stepDepth)), 1, kMaxTerraces);
  for (int k = 1; k <= terraces; ++k) {
    const double inner = reach + k * t.stepDepth;
    const double width = k == terraces ? kLandingDepth : t.stepDepth, outer = inner + width;
    const double top = k * t.stepHeight, middle = (inner + outer) / 2;
    stair.push_back({0, middle, outer, width / 2, top});
    stair.push_back({0, -middle, outer, width / 2, top});
    stair.push_back({middle, 0, width / 2, inner, top});
    stair.push_back({-middle, 0, width / 2, inner, top});
  }
  return stair;
}

HeightField heightFieldOf(const Terrain& t) {
  if (t.kind == TerrainKind::Heightmap) {
    // The map bilinearly resampled to cells of at most kFieldSpacing (its own samples kept when finer).
    auto samplesAlong = [](double size, int given) {
      return std::clamp(static_cast<int>(std::ceil(size / kFieldSpacing)) + 1, given,
                        std::max(given, kMaxFieldSamples));
    };
    const int columns = samplesAlong(t.sizeX, t.columns), rows = samplesAlong(t.sizeY, t.rows);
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
        metres.push_back(t.maxHeight * h);
      }
    }
    return fieldOf(std::move(metres), rows, columns, t.sizeX / 2, t.sizeY / 2);
  }
  const double half = kGeneratedHalfExtent;
  if (t.kind != TerrainKind::Rough) throw Error("a " + terrainKindName(t.kind) + " terrain has no height field");
  const double spacing = std::min(t.wavelength / 5, kFieldSpacing);
  const int samples = std::min(2 * static_cast<int>(std::ceil(half / spacing)) + 1, kMaxFieldSamples);
  const ValueNoise noise(t.wavelength, half, t.seed);
  std::vector<double> metres;
  metres.reserve(static_cast<size_t>(samples) * static_cast<size_t>(samples));
  for (int r = 0; r < samples; ++r)
    for (int c = 0; c < samples; ++c) {
      const double x = -half + 2 * half * c / (samples - 1), y = -half + 2 * half * r / (samples - 1);
      metres.push_back(t.amplitude * noise.at(x, y));
    }
  return fieldOf(std::move(metres), samples, samples, half, half);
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

std::array<std::array<double, 3>, 3> slopeRotation(const Terrain& t) {
  std::array<std::array<double, 3>, 3> r{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  if (t.kind != TerrainKind::Slope) return r;
  // A turn by the slope about the horizontal axis (sin a, −cos a, 0): +x along the azimuth rises.
  const double a = t.azimuthDeg * kDegToRad, s = t.slopeDeg * kDegToRad;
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

}  // namespace hormodular
