// SPDX-License-Identifier: GPL-3.0-or-later
// The printed parts drawn as the modules: visual meshes that leave the physics alone.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/cad/module_meshes.hpp"
#include "hormodular/cad/openscad.hpp"
#include "hormodular/viz/render.hpp"
#include "required_tools.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

// A closed box, outward winding, in the module frame: stands in for a part where openscad is not
// needed.
cad::Mesh boxMesh(const cad::Vec3& low, const cad::Vec3& high) {
  cad::Mesh mesh;
  auto corner = [&](int i) {
    return cad::Vec3{i & 1 ? high[0] : low[0], i & 2 ? high[1] : low[1], i & 4 ? high[2] : low[2]};
  };
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    mesh.triangles.push_back({corner(f[0]), corner(f[1]), corner(f[2])});
    mesh.triangles.push_back({corner(f[0]), corner(f[2]), corner(f[3])});
  }
  return mesh;
}

ModuleMeshes boxMeshes() {
  const cad::Mesh body = boxMesh({-0.02, -0.04, -0.02}, {0.02, 0, 0.02});
  const cad::Mesh head = boxMesh({-0.02, 0, -0.02}, {0.02, 0.04, 0.02});
  EXPECT_GT(body.volume(), 0);
  EXPECT_EQ(body.badEdgeCount(), 0u);
  return {cad::binaryStl(body), cad::binaryStl(head)};
}

std::vector<double> trajectory(const MujocoModelPtr& model) {
  MujocoSimulation simulation(model);
  std::vector<double> states;
  for (int k = 0; k < 200; ++k) {
    std::vector<double> targets(static_cast<size_t>(simulation.jointCount()));
    for (size_t j = 0; j < targets.size(); ++j) targets[j] = 50 * std::sin(0.05 * k + static_cast<double>(j));
    simulation.setJointTargets(targets);
    simulation.step(4);
    const mjModel* m = model->model();
    for (int i = 0; i < m->nq; ++i) states.push_back(simulation.data()->qpos[i]);
  }
  return states;
}

TEST(ModuleMeshes, AreDrawnButNeverTouchNorWeigh) {
  for (const char* physics : {"default", "round1"}) {  // listed pairs and MuJoCo's broad phase
    SCOPED_TRACE(physics);
    const auto robot = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
    const SimulationSettings settings = physicsPreset(physics).value();
    const auto plain = MujocoModel::build(robot, settings);
    const auto meshed = MujocoModel::build(robot, settings, boxMeshes());
    EXPECT_EQ(meshed->model()->nmesh, 2);
    EXPECT_EQ(meshed->model()->ngeom, plain->model()->ngeom + 2 * robot->moduleCount());
    const auto a = trajectory(plain), b = trajectory(meshed);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "qpos differs at " << i;  // bit for bit
  }
}

TEST(ModuleMeshes, ThePrintedPartsSitInTheModulesBoxes) {
  const auto openscad = cad::findOpenscad();
  if (!openscad) SKIP_UNLESS_REQUIRED("openscad is not installed (./run deps installs it)");
  for (const std::string name : {"futaba-s3003", "towerpro-sg90"}) {
    SCOPED_TRACE(name);
    const cad::ModuleRecipe recipe = cad::moduleRecipe(name);
    const cad::ModuleGeometry geometry =
        cad::deriveModule(cad::loadServo(recipe.servo), cad::loadBoard(recipe.board), recipe.horn);
    const auto folder =
        std::filesystem::temp_directory_path() / ("hormodular-meshes-test-" + name + "-" + std::to_string(::getpid()));
    const cad::HalfMeshes halves = cad::printedHalfMeshes(geometry, folder);
    const ModuleShape& shape = cad::simulatedModule(name);
    // Body half: y in [-length/2, 0]; head half: y in [0, length/2]; both within the box across.
    const auto body = halves.body.bounds(), head = halves.head.bounds();
    EXPECT_NEAR(body.min[1], -shape.length / 2, 1e-4);
    EXPECT_NEAR(head.max[1], shape.length / 2, 1e-4);
    EXPECT_LT(body.max[1], head.max[1]);
    for (const auto& box : {body, head})
      for (int axis : {0, 2}) {
        EXPECT_NEAR(box.max[axis] - box.min[axis], shape.width, 1e-4);
        EXPECT_NEAR(box.max[axis] + box.min[axis], 0, 1e-4);  // centred on the hinge axis
      }
    EXPECT_GT(halves.body.volume(), 0);  // still outward after the turn
    EXPECT_GT(halves.head.volume(), 0);
    // A folder of the other module's parts is refused, naming the file.
    if (name == "towerpro-sg90") {
      const cad::ModuleRecipe standard = cad::moduleRecipe("futaba-s3003");
      try {
        cad::printedHalfMeshes(
            cad::deriveModule(cad::loadServo(standard.servo), cad::loadBoard(standard.board), standard.horn), folder);
        FAIL() << "took the small module's parts for the standard module";
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("lower.stl"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("module-cad --servo futaba-s3003"), std::string::npos) << e.what();
      }
    }
    std::filesystem::remove_all(folder);
  }
}

TEST(ModuleMeshes, RenderTheModulesInTheirColours) {
  const auto robot = loadRobotFile(kSource / "robots/kusanagi-2.xml").robot;
  const auto model = MujocoModel::build(robot, {}, boxMeshes());
  MujocoSimulation sim(model);
  RenderOptions options;
  options.width = 160;
  options.height = 120;
  OffscreenRenderer renderer(*model, options);
  const std::vector<Rgba> green(2, Rgba{0, 1, 0, 1});
  const Image coloured = renderer.render(sim, green);
  long greenPixels = 0;
  for (size_t i = 0; i + 2 < coloured.rgb.size(); i += 3)
    greenPixels += coloured.rgb[i + 1] > 2 * coloured.rgb[i] + 40 && coloured.rgb[i + 1] > 2 * coloured.rgb[i + 2] + 40;
  EXPECT_GT(greenPixels, 100);  // the meshes take the module colours (the boxes are hidden)
}

}  // namespace
}  // namespace hormodular
