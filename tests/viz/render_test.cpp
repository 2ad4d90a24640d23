// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/viz/render.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <optional>

#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"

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

  // The role palette, as the hormone controller's roles give it (head red, limbs blue, legs green):
  // each role's colour shows where the plain frame has none of it.
  const ProtocolOutcome roles = runProtocolDry(robot, ModuleProgramSetup{Protocol::tree(), nullptr});
  std::vector<Rgba> palette;
  for (const auto& m : roles.modules) palette.push_back(roleColour(roleName(m.role)));
  const Image coloured = renderer.render(sim, palette);
  const auto count = [](const Image& im, int channel) {  // pixels where one channel clearly dominates
    long n = 0;
    for (size_t i = 0; i + 2 < im.rgb.size(); i += 3) {
      const int c = im.rgb[i + static_cast<size_t>(channel)];
      const int a = im.rgb[i + static_cast<size_t>((channel + 1) % 3)];
      const int b = im.rgb[i + static_cast<size_t>((channel + 2) % 3)];
      n += c > a + 60 && c > b + 60;
    }
    return n;
  };
  for (const auto& [role, channel] : {std::pair{"head", 0}, std::pair{"leg", 1}, std::pair{"limb", 2}}) {
    // The same frame with this role's modules in the grey of "unknown": its colour goes away.
    std::vector<Rgba> without = palette;
    int modules = 0;
    for (size_t i = 0; i < roles.modules.size(); ++i)
      if (roleName(roles.modules[i].role) == role) {
        without[i] = roleColour("unknown");
        ++modules;
      }
    ASSERT_GT(modules, 0) << "the tripod has a " << role;
    EXPECT_GT(count(coloured, channel) - count(renderer.render(sim, without), channel), 20)
        << role << ": its modules show in its colour";
  }
  EXPECT_EQ(roleColour("unknown"), roleColour("anything else"));
  EXPECT_NE(roleColour("head"), roleColour("leg"));
}

// Python renders many times in one process: each renderer makes and frees its own context, and
// the last frame equals the first (the GL libraries stay loaded; MuJoCo keeps their entry points).
TEST(Render, RenderersOneAfterAnotherInOneProcessDrawTheSameFrame) {
  const auto robot = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  const auto model = MujocoModel::build(robot, {});
  MujocoSimulation sim(model);
  RenderOptions options;
  options.width = 96;
  options.height = 72;
  std::optional<Image> first;
  for (int i = 0; i < 4; ++i) {
    options.width = i % 2 ? 80 : 96;  // a new size each time, as a new frame size makes a new renderer
    OffscreenRenderer renderer(*model, options);
    const Image frame = renderer.render(sim);
    EXPECT_GT(variance(frame), 50.0) << "renderer " << i;
    if (i % 2 == 0) {
      if (!first)
        first = frame;
      else
        EXPECT_EQ(frame.rgb, first->rgb) << "renderer " << i;
    }
  }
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
