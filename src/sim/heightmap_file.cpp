// SPDX-License-Identifier: GPL-3.0-or-later
// A heightmap terrain's file: a CSV of heights in [0, 1] or a grey PNG of 1–16 bits, read exactly.
#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "hormodular/error.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"
#include "sim/terrain_kinds.hpp"

namespace hormodular {

namespace {

constexpr unsigned kMaxHeightmapSide = 4096;  // pixels or cells a side: 16 million heights

std::vector<std::string> splitCells(const std::string& text) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, ',')) parts.push_back(part);
  if (!text.empty() && text.back() == ',') parts.emplace_back();
  return parts;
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
    const auto cells = splitCells(line);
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

}  // namespace

void readHeightmapFile(Terrain& t, const std::string& what) {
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

}  // namespace hormodular
