// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/viz/render.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "hormodular/hormones/hormone_controller.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

double variance(const Image& image) {
  double sum = 0, sq = 0;
  for (auto v : image.rgb) {
    sum += v;
    sq += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(image.rgb.size());
  return sq / n - (sum / n) * (sum / n);
}

TEST(Render, FramesShowTheRobotInItsRoleColours) {
  const auto robot = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  const auto model = MujocoModel::build(robot, {});
  MujocoSimulation sim(model);
  RenderOptions options;
  options.width = 160;
  options.height = 120;
  OffscreenRenderer renderer(*model, options);
  const Image plain = renderer.render(sim);
  ASSERT_EQ(plain.rgb.size(), 160u * 120u * 3u);
  EXPECT_GT(variance(plain), 50.0);  // not a blank frame

  // Everything pure green: the robot's pixels turn green.
  const std::vector<Rgba> green(7, Rgba{0, 1, 0, 1});
  const Image coloured = renderer.render(sim, green);
  auto greenish = [](const Image& im) {
    long n = 0;
    for (size_t i = 0; i + 2 < im.rgb.size(); i += 3)
      n += im.rgb[i + 1] > 2 * im.rgb[i] + 40 && im.rgb[i + 1] > 2 * im.rgb[i + 2] + 40;
    return n;
  };
  EXPECT_GT(greenish(coloured), 100);
  EXPECT_EQ(greenish(plain), 0);
  EXPECT_EQ(roleColour("unknown"), roleColour("anything else"));
  EXPECT_NE(roleColour("head"), roleColour("leg"));
}

TEST(Render, MissingRendererIsTheDocumentedError) {
  const auto robot = loadRobotFile(kSource / "robots/kusanagi-2.xml").robot;
  const auto model = MujocoModel::build(robot, {});
  RenderOptions none;
  none.gl = GlBackend::None;
  try {
    OffscreenRenderer renderer(*model, none);
    FAIL() << "made a context";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no offscreen OpenGL"), std::string::npos) << e.what();
  }
}

// The OSMesa fallback is tested through the CLI (tests/cli): MuJoCo's GL loader binds to the first
// GL library of a process, so one process cannot try both.

}  // namespace
}  // namespace hormodular
