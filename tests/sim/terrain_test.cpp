// SPDX-License-Identifier: GPL-3.0-or-later
// Terrains (--terrain): parsing and its refusals, the generated ground against MuJoCo's own
// geometry, and physics checks that do not depend on our numbers.
#include "hormodular/sim/terrain.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <png.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "error_text.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/sim/mjcf.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "sim/mujoco_internal.hpp"

namespace hormodular {
namespace {

using hormodular::testing::errorOf;

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

#define EXPECT_CONTAINS(text, part)                                \
  do {                                                             \
    const std::string message_ = (text);                           \
    EXPECT_NE(message_.find(part), std::string::npos) << message_; \
  } while (0)

RobotPtr robot(const std::string& file) {
  return loadRobotFile(kSource / "robots" / file).robot;
}

class Scratch {
 public:
  Scratch() : dir_(std::filesystem::temp_directory_path() / ("hormodular-terrain-" + std::to_string(getpid()))) {
    std::filesystem::create_directories(dir_);
  }
  ~Scratch() { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return (dir_ / name).string();
  }
  std::string png(const std::string& name, int width, int height, bool colour, unsigned char value) const {
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    image.width = static_cast<png_uint_32>(width);
    image.height = static_cast<png_uint_32>(height);
    image.format = colour ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
    std::vector<png_byte> pixels(PNG_IMAGE_SIZE(image), value);
    const std::string file = (dir_ / name).string();
    EXPECT_TRUE(png_image_write_to_file(&image, file.c_str(), 0, pixels.data(), 0, nullptr)) << image.message;
    return file;
  }

 private:
  std::filesystem::path dir_;
};

SimulationSettings on(const std::string& spec) {
  SimulationSettings s;
  s.terrain = parseTerrain(spec);
  return s;
}

RunResult walk(const RobotPtr& r, const Genotype& g, double seconds, const SimulationSettings& s) {
  MujocoSimulation sim(MujocoModel::build(r, s));
  OpenLoopController controller(g);
  RunOptions options;
  options.duration = seconds;
  return runController(sim, controller, options);
}

Genotype tripodGait() {
  return readGenotype(kSource / "gaits/evolved/multidof-7-tripod.genotype", 7, nullptr);
}

Genotype still(int modules) {
  Genotype g;
  g.modules.assign(static_cast<size_t>(modules), OscillatorParams{0, 0, 0});
  g.frequency = 1.0;
  return g;
}

TEST(Terrain, SpecsParseAndPrintBack) {
  for (const std::string spec : {"flat", "slope:10", "slope:5:90", "rough:0.02:0.25:7", "steps:0.015:0.1",
                                 "rough:0.01:0.3:1,friction=0.6", "flat,friction=0.1"})
    EXPECT_EQ(terrainSpec(parseTerrain(spec)), spec);
  EXPECT_EQ(terrainSpec(parseTerrain("rough:0.02:0.25")), "rough:0.02:0.25:1");  // the default seed, written out
  EXPECT_TRUE(parseTerrain("flat").flat());
  EXPECT_FALSE(parseTerrain("flat,friction=0.5").flat());
}

TEST(Terrain, BadSpecsAreRefusedNamingTheFlagAndTheProblem) {
  const std::pair<const char*, const char*> cases[] = {
      {"slope:95", "slope 95 is out of range"},
      {"slope:nan", "slope nan is not a finite number"},
      {"rough:-1:0.2", "amplitude -1 is out of range"},
      {"rough:0.02:0", "wavelength 0 is out of range"},
      {"rough:0.02:inf", "wavelength inf"},
      {"rough:0.02:0.25:-1", "seed -1"},
      {"rough:0.02:0.25:1.5", "seed 1.5"},
      {"steps:0.015:0", "step depth 0"},
      {"steps:1e300:0.1", "step height 1e300"},
      {"bumpy:1", "unknown terrain \"bumpy\""},
      {"", "an empty terrain"},
      {"slope", "not of the form slope:DEG"},
      {"flat:1", "not of the form flat"},
      {"flat,grip=1", "the only option is friction=F"},
      {"flat,friction=-1", "friction -1 is out of range"},
      {"flat,friction=", "the ground's friction is missing (expected a number in [0, 10])"},
      {"slope:", "the slope is missing"},
      {"heightmap:x.csv:1:1", "not of the form heightmap:FILE"},
  };
  for (const auto& [spec, problem] : cases) {
    const std::string error = errorOf([&] { parseTerrain(spec); });
    EXPECT_CONTAINS(error, "--terrain: ");
    EXPECT_CONTAINS(error, problem);
  }
}

TEST(Terrain, BadHeightmapsAreRefusedNamingTheFileAndLine) {
  Scratch scratch;
  int files = 0;
  const auto csv = [&](const std::string& text) {
    return scratch.write("map" + std::to_string(++files) + ".csv", text);
  };
  std::string wide = "0";
  for (int column = 1; column <= 4096; ++column) wide += ",0";
  wide += "\n";
  const std::pair<std::string, const char*> cases[] = {
      {"heightmap:" + csv("0,0\n0,nan\n") + ":1:1:0.1", "2: cell 2: the height nan is not a finite number"},
      {"heightmap:" + csv("0,0\n0,\n") + ":1:1:0.1", "2: cell 2 is blank"},
      {"heightmap:" + csv("0,0\n\n0,0\n") + ":1:1:0.1", "2: a blank line"},
      {"heightmap:" + csv("0,0\n0,0,0\n") + ":1:1:0.1", "2: a ragged row: 3 cells where row 1 has 2"},
      {"heightmap:" + csv("0,0\n0,1.5\n") + ":1:1:0.1", "the height 1.5 is out of range"},
      {"heightmap:" + csv("0,0,0\n") + ":1:1:0.1", "at least 2 × 2 heights, this one has 1 × 3"},
      {"heightmap:" + csv(wide) + ":1:1:0.1", "1: a heightmap has at most 4096 rows and columns"},
      {"heightmap:" + csv("0,0\n0,0\n") + ":1:1:0", "highest height 0 is out of range"},
      {"heightmap:" + csv("0,0\n0,0\n") + ":1:1:inf", "highest height inf is not a finite number"},
      {"heightmap:" + scratch.png("colour.png", 4, 4, true, 9) + ":1:1:0.1", "colour.png: a colour PNG"},
      {"heightmap:" + scratch.write("broken.png", "not a png") + ":1:1:0.1", "broken.png: not a readable PNG"},
      {"heightmap:" + scratch.write("map.txt", "0,0\n0,0\n") + ":1:1:0.1", "must be a .csv of heights or a grey .png"},
      {"heightmap:/nonexistent/map.csv:1:1:0.1", "/nonexistent/map.csv"},
  };
  for (const auto& [spec, problem] : cases) EXPECT_CONTAINS(errorOf([&] { parseTerrain(spec); }), problem);
}

// A PNG written with libpng's low-level writer: the samples exactly as given (no gamma chunk, no
// conversion), any bit depth and colour type, optionally interlaced.
std::string writeRawPng(const std::string& file, int width, int height, int bitDepth, int colourType,
                        const std::vector<unsigned>& samples, bool interlaced = false) {
  FILE* out = std::fopen(file.c_str(), "wb");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, out);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), bitDepth, colourType,
               interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (colourType == PNG_COLOR_TYPE_PALETTE) {
    png_color palette[2] = {{0, 0, 0}, {255, 255, 255}};
    png_set_PLTE(png, info, palette, 2);
  }
  png_write_info(png, info);
  const int channels = (colourType == PNG_COLOR_TYPE_GRAY_ALPHA) ? 2 : 1;
  const int bytesPerSample = bitDepth == 16 ? 2 : 1;
  std::vector<std::vector<png_byte>> rows(static_cast<size_t>(height));
  for (int r = 0; r < height; ++r) {
    auto& row = rows[static_cast<size_t>(r)];
    for (int c = 0; c < width * channels; ++c) {
      const unsigned v = samples[static_cast<size_t>(r * width * channels + c)];
      if (bitDepth < 8) {  // packed, the first sample in the highest bits
        const int perByte = 8 / bitDepth;
        if (c % perByte == 0) row.push_back(0);
        row.back() = static_cast<png_byte>(row.back() | (v << (8 - bitDepth * (c % perByte + 1))));
        continue;
      }
      if (bytesPerSample == 2) row.push_back(static_cast<png_byte>(v >> 8));
      row.push_back(static_cast<png_byte>(v & 0xff));
    }
  }
  std::vector<png_bytep> pointers;
  for (auto& row : rows) pointers.push_back(row.data());
  png_write_image(png, pointers.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(out);
  return file;
}

// Every sample is read exactly: a 16-bit grey PNG gives sample / 65535 (it went through libpng's
// simplified API before, which turned 16-bit linear values into 8-bit sRGB: 1000 read as 0.216),
// an 8-bit one sample / 255, interlaced or not; the same heights in 8 and 16 bits agree.
TEST(Terrain, PngSamplesAreReadExactlyAtEveryBitDepth) {
  Scratch scratch;
  const std::string folder = std::filesystem::path(scratch.write("x", "")).parent_path().string();
  const std::vector<unsigned> wide = {0, 1000, 32768, 65535, 257, 12345};
  for (bool interlaced : {false, true}) {
    const std::string file = writeRawPng(folder + "/sixteen" + std::to_string(interlaced) + ".png", 3, 2, 16,
                                         PNG_COLOR_TYPE_GRAY, wide, interlaced);
    const Terrain t = parseTerrain("heightmap:" + file + ":1:1:0.1");
    ASSERT_EQ(t.rows, 2);
    ASSERT_EQ(t.columns, 3);
    for (size_t i = 0; i < wide.size(); ++i) EXPECT_EQ(t.heights[i], wide[i] / 65535.0) << i;
  }
  const std::vector<unsigned> narrow = {0, 51, 128, 255};
  const Terrain eight = parseTerrain(
      "heightmap:" + writeRawPng(folder + "/eight.png", 2, 2, 8, PNG_COLOR_TYPE_GRAY, narrow) + ":1:1:0.1");
  std::vector<unsigned> sameIn16;
  for (unsigned v : narrow) sameIn16.push_back(v * 257);  // 255 · 257 = 65535
  const Terrain sixteen = parseTerrain(
      "heightmap:" + writeRawPng(folder + "/same16.png", 2, 2, 16, PNG_COLOR_TYPE_GRAY, sameIn16) + ":1:1:0.1");
  for (size_t i = 0; i < narrow.size(); ++i) {
    EXPECT_EQ(eight.heights[i], narrow[i] / 255.0) << i;
    EXPECT_DOUBLE_EQ(sixteen.heights[i], eight.heights[i]) << i;
  }
  const Terrain oneBit = parseTerrain(
      "heightmap:" + writeRawPng(folder + "/one.png", 2, 2, 1, PNG_COLOR_TYPE_GRAY, {0, 1, 1, 0}) + ":1:1:0.1");
  EXPECT_EQ(oneBit.heights, (std::vector<double>{0, 1, 1, 0}));
}

// Images whose brightness is not one height are refused, not silently flattened onto a background.
TEST(Terrain, PngsWithTransparencyOrAPaletteAreRefused) {
  Scratch scratch;
  const std::string folder = std::filesystem::path(scratch.write("x", "")).parent_path().string();
  const std::string alpha =
      writeRawPng(folder + "/alpha.png", 2, 2, 8, PNG_COLOR_TYPE_GRAY_ALPHA, {0, 255, 9, 0, 40, 128, 255, 255});
  EXPECT_CONTAINS(errorOf([&] { parseTerrain("heightmap:" + alpha + ":1:1:0.1"); }),
                  "alpha.png: a PNG with transparency");
  const std::string palette = writeRawPng(folder + "/palette.png", 2, 2, 8, PNG_COLOR_TYPE_PALETTE, {0, 1, 1, 0});
  EXPECT_CONTAINS(errorOf([&] { parseTerrain("heightmap:" + palette + ":1:1:0.1"); }), "palette.png: a palette PNG");
  std::string bytes = scratch.write("cut.png", "");
  {
    std::ifstream in(writeRawPng(folder + "/whole.png", 3, 2, 16, PNG_COLOR_TYPE_GRAY, {1, 2, 3, 4, 5, 6}),
                     std::ios::binary);
    std::string whole((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    scratch.write("cut.png", whole.substr(0, whole.size() - 20));
  }
  EXPECT_CONTAINS(errorOf([&] { parseTerrain("heightmap:" + bytes + ":1:1:0.1"); }), "cut.png: not a readable PNG");
}

// A PNG that says it is 0 × 0 (libpng cannot write one): its IHDR with a width and height of 0.
TEST(Terrain, AnEmptyPngIsRefused) {
  Scratch scratch;
  std::string bytes = "\x89PNG\r\n\x1a\n";
  const unsigned char ihdr[] = {0, 0, 0, 13, 'I', 'H', 'D', 'R', 0, 0, 0, 0, 0, 0, 0, 0, 8, 0, 0, 0, 0};
  bytes.append(reinterpret_cast<const char*>(ihdr), sizeof ihdr);
  const uLong crc = crc32(crc32(0, nullptr, 0), ihdr + 4, 17);
  for (int shift : {24, 16, 8, 0}) bytes.push_back(static_cast<char>((crc >> shift) & 0xff));
  const std::string file = scratch.write("empty.png", bytes);
  EXPECT_CONTAINS(errorOf([&] { parseTerrain("heightmap:" + file + ":1:1:0.1"); }), "empty.png: ");
}

// MuJoCo's surface, found by casting rays down, is the field we generated: rows along y with the
// map's first row at +y, columns along x.
TEST(Terrain, TheHeightmapLiesWhereItsFileSays) {
  Scratch scratch;
  // Two rows, three columns: high at the map's top-right (+x, +y).
  const std::string file = scratch.write("map.csv", "0,0.5,1\n0,0,0\n");
  SimulationSettings s = on("heightmap:" + file + ":2:1:0.1");
  const auto model = MujocoModel::build(robot("multidof-7-tripod.xml"), s);
  const mjModel* m = model->model();
  mjData* d = mj_makeData(m);
  mj_forward(m, d);
  const int floor = mj_name2id(m, mjOBJ_GEOM, "floor");
  auto heightAt = [&](double x, double y) {
    const mjtNum from[3] = {x, y, 5}, down[3] = {0, 0, -1};
    int geom = -1;
    const mjtNum distance = mj_ray(m, d, from, down, nullptr, 1, -1, &geom);
    EXPECT_EQ(geom, floor);
    return 5 - distance;
  };
  EXPECT_NEAR(heightAt(0.999, 0.499), 0.1, 1e-3);
  EXPECT_NEAR(heightAt(0.0, 0.499), 0.05, 1e-3);
  EXPECT_NEAR(heightAt(-0.999, 0.499), 0.0, 1e-3);
  EXPECT_NEAR(heightAt(0.999, -0.499), 0.0, 1e-3);
  mj_deleteData(d);
}

// Steps are terraces rising away from the start in every direction, one step a depth.
TEST(Terrain, StepsRiseAwayFromTheStartInEveryDirection) {
  const auto model = MujocoModel::build(robot("multidof-7-tripod.xml"), on("steps:0.02:0.1"));
  const mjModel* m = model->model();
  mjData* d = mj_makeData(m);
  mj_forward(m, d);
  const mjtNum down[3] = {0, 0, -1};
  auto groundAt = [&](double x, double y) {
    const mjtNum from[3] = {x, y, 5};
    int geom = -1;
    const mjtNum distance = mj_ray(m, d, from, down, nullptr, 1, -1, &geom);
    EXPECT_EQ(m->geom_bodyid[geom], 0);  // the ground, beyond the robot
    return 5 - distance;
  };
  for (const auto& [dx, dy] : {std::pair{1.0, 0.0}, {-1.0, 0.0}, {0.0, 1.0}, {0.0, -1.0}, {0.7, 0.7}}) {
    const double near = groundAt(0.5 * dx, 0.5 * dy), far = groundAt(dx, dy);
    EXPECT_GE(near, 0.02 - 1e-9) << dx << " " << dy;
    EXPECT_NEAR(std::remainder(near, 0.02), 0, 1e-9);  // whole steps
    EXPECT_NEAR(far - near, 0.02 * 5 * std::max(std::abs(dx), std::abs(dy)), 0.02 + 1e-9) << dx << " " << dy;
  }
  mj_deleteData(d);
}

TEST(Terrain, RoughGroundStaysWithinItsAmplitudeAndDependsOnItsSeed) {
  const HeightField a = heightFieldOf(parseTerrain("rough:0.02:0.25:7"));
  const HeightField b = heightFieldOf(parseTerrain("rough:0.02:0.25:7"));
  const HeightField c = heightFieldOf(parseTerrain("rough:0.02:0.25:8"));
  EXPECT_EQ(a.data, b.data);
  EXPECT_NE(a.data, c.data);
  EXPECT_GE(a.bottom, -0.02);
  EXPECT_LE(a.bottom + a.elevation, 0.02);
  EXPECT_GT(a.elevation, 0.02);  // it uses most of its range
}

// The robot starts on the ground under it, never inside it: no contact penetrates at the start,
// and it does not fall far before touching.
TEST(Terrain, TheRobotStartsOnTheGroundNeverInsideIt) {
  // On ground this rough (±5 cm bumps 10 cm apart) the robot rests on its highest bump and tips over.
  const std::pair<std::string, double> grounds[] = {{"rough:0.02:0.25:7", 0.01},
                                                    {"rough:0.05:0.1:3", 0.05},
                                                    {"slope:20", 0.01},
                                                    {"steps:0.015:0.1", 0.01},
                                                    {"flat", 0.01}};
  for (const auto& [spec, fall] : grounds) {
    const auto model = MujocoModel::build(robot("multidof-9-quad.xml"), on(spec));
    MujocoSimulation sim(model);
    const mjData* d = sim.data();
    for (int k = 0; k < d->ncon; ++k) EXPECT_GE(d->contact[k].dist, -1e-6) << spec;
    const double start = sim.centre()[2];
    sim.setJointTargets(std::vector<double>(9, 0.0));
    sim.advance(1.0);
    EXPECT_GT(sim.centre()[2], start - fall) << spec;
  }
}

// tan 20° ≈ 0.36: a robot holding still stays put with friction 1 and slides with 0.1.
TEST(Terrain, ARobotHoldingStillOnATwentyDegreeSlopeSlidesOnlyWithLowFriction) {
  const auto quad = robot("multidof-9-quad.xml");
  const RunResult grippy = walk(quad, still(9), 3.0, on("slope:20,friction=1"));
  const RunResult slippery = walk(quad, still(9), 3.0, on("slope:20,friction=0.1"));
  EXPECT_LT(*grippy.distance, 0.01);
  EXPECT_GT(*slippery.distance, 0.3);
  EXPECT_LT(*slippery.climb, -0.1);  // down the slope
}

// A height field of zeros is the flat floor, and a plateau the flat floor at its height. Not bit
// for bit: MuJoCo 2.2.2 collides a box with a height field one triangular prism at a time (one
// contact each, from libccd), not by the box–plane test, and the tripod walks 9 % slower on it
// (docs/terrain.md). A field in the wrong place or at the wrong height fails by far more.
TEST(Terrain, AHeightmapOfZerosAndAPlateauWalkAsOnTheFlat) {
  Scratch scratch;
  const auto tripod = robot("multidof-7-tripod.xml");
  const Genotype gait = tripodGait();
  const double flat = *walk(tripod, gait, 10.0, {}).speed;
  const std::string zeros = scratch.write("zeros.csv", "0,0,0\n0,0,0\n0,0,0\n");
  const std::string ones = scratch.write("ones.csv", "1,1,1\n1,1,1\n1,1,1\n");
  const RunResult onZeros = walk(tripod, gait, 10.0, on("heightmap:" + zeros + ":12:12:0.05"));
  const RunResult onPlateau = walk(tripod, gait, 10.0, on("heightmap:" + ones + ":12:12:0.05"));
  EXPECT_NEAR(*onZeros.speed, flat, 0.12 * flat);
  EXPECT_NEAR(*onPlateau.speed, flat, 0.12 * flat);
  EXPECT_NEAR(*onPlateau.speed, *onZeros.speed, 0.02 * flat);
  EXPECT_NEAR(*onPlateau.climb, 0.0, 0.01);
}

TEST(Terrain, FlatIsTodaysFloorBitForBit) {
  // The golden is the floor before terrains existed: the README at 7859e3f~1 (the commit before
  // --terrain) published Kusanagi-2's open-loop gait walking 0.4401 m in 10 s (docs/cli.md still
  // does). `flat`, said or left out, is that floor: the same distance to the printed digits, and
  // the same run bit for bit whichever way it is asked for.
  const auto kusanagi = robot("kusanagi-2.xml");
  const Genotype gait = readGenotype(kSource / "gaits/kusanagi-2.genotype", kusanagi->moduleCount(), nullptr);
  const RunResult onFlat = walk(kusanagi, gait, 10.0, on("flat"));
  const RunResult byDefault = walk(kusanagi, gait, 10.0, SimulationSettings{});
  ASSERT_TRUE(onFlat.distance && byDefault.distance);
  EXPECT_NEAR(*onFlat.distance, 0.4401, 0.5e-4);
  EXPECT_EQ(*onFlat.distance, *byDefault.distance);
  // And the floor is a plane: no height field is written for it.
  EXPECT_EQ(generateMjcf(*kusanagi, on("flat")).main.find("hfield"), std::string::npos);
}

TEST(Terrain, StepsAndSlopesAreClimbed) {
  const auto tripod = robot("multidof-7-tripod.xml");
  const RunResult up = walk(tripod, tripodGait(), 10.0, on("slope:5"));
  const RunResult down = walk(tripod, tripodGait(), 10.0, on("slope:5:180"));
  ASSERT_TRUE(up.climb && down.climb);
  // The tripod's gait walks along +x: uphill on slope:5, downhill with the azimuth turned round.
  EXPECT_GT(*up.climb, 0.01);
  EXPECT_LT(*down.climb, -0.01);
  EXPECT_NEAR(*up.climb, *up.distance * std::tan(5 * std::numbers::pi / 180), 0.02);
}

TEST(Terrain, TheGroundHasAFrictionOfItsOwn) {
  const std::string mjcf = generateMjcf(*robot("multidof-7-tripod.xml"), on("flat,friction=0.6")).main;
  EXPECT_CONTAINS(mjcf, "<geom name=\"floor\" type=\"plane\" size=\"20 20 0.1\" material=\"floor\" friction=\"0.6");
  EXPECT_CONTAINS(mjcf, "<pair geom1=\"floor\" geom2=\"m0_body\" friction=\"0.6 0.6");
}

}  // namespace
}  // namespace hormodular
