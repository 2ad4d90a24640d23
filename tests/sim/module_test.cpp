// SPDX-License-Identifier: GPL-3.0-or-later
// One set of module dimensions: the simulated module is the printable one's (cad::deriveModule).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/sim/mjcf.hpp"
#include "hormodular/sim/mujoco_backend.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

cad::ModuleGeometry cadOf(const std::string& module) {
  const cad::ModuleRecipe recipe = cad::moduleRecipe(module);
  return cad::deriveModule(cad::loadServo(recipe.servo), cad::loadBoard(recipe.board), recipe.horn);
}

// The simulation models the module to 0.1 mm.
constexpr double kTenthMm = 0.05e-3 + 1e-12;

TEST(SimulatedModule, ItsBoxesAreTheCadsOuterDimensions) {
  for (const std::string& name : cad::simulatedModuleNames()) {
    SCOPED_TRACE(name);
    const cad::ModuleGeometry geometry = cadOf(name);
    EXPECT_DOUBLE_EQ(geometry.assembledHeight, 2 * geometry.hingeHeight);  // hinge in the middle
    const auto model = MujocoModel::build(loadRobotFile(kSource / "robots/kusanagi-2.xml").robot, withModule({}, name));
    const mjModel* m = model->model();
    for (const std::string& geom : {moduleBodyName(0), moduleHeadName(0), moduleBodyName(1), moduleHeadName(1)}) {
      const int id = mj_name2id(m, mjOBJ_GEOM, geom.c_str());
      ASSERT_GE(id, 0);
      const double* half = m->geom_size + 3 * id;
      // Box across the hinge axis, along the long axis (half a module each), and across.
      EXPECT_NEAR(2 * half[0], geometry.side * 1e-3, kTenthMm) << geom;
      EXPECT_NEAR(4 * half[1], geometry.assembledHeight * 1e-3, kTenthMm) << geom;
      EXPECT_NEAR(2 * half[2], geometry.side * 1e-3, kTenthMm) << geom;
      // Each half sits on its side of the hinge.
      EXPECT_NEAR(std::abs(m->geom_pos[3 * id + 1]), half[1], 1e-12) << geom;
    }
    // Front to back, two bolted modules are one assembled height apart.
    const int body0 = mj_name2id(m, mjOBJ_BODY, moduleBodyName(0).c_str());
    const int body1 = mj_name2id(m, mjOBJ_BODY, moduleBodyName(1).c_str());
    mjData* d = mj_makeData(m);
    mj_forward(m, d);
    double pitch = 0;
    for (int k = 0; k < 3; ++k) pitch += std::pow(d->xpos[3 * body0 + k] - d->xpos[3 * body1 + k], 2);
    mj_deleteData(d);
    EXPECT_NEAR(std::sqrt(pitch), geometry.assembledHeight * 1e-3, kTenthMm);
  }
}

TEST(SimulatedModule, SideConnectorsSitWhereTheCadDrillsThem) {
  for (const std::string name : {"futaba-s3003", "towerpro-sg90"}) {
    SCOPED_TRACE(name);
    const cad::ModuleGeometry geometry = cadOf(name);
    const ModuleShape& shape = cad::simulatedModule(name);
    EXPECT_EQ(shape.sideConnectors, geometry.sideConnectors);
    if (!geometry.sideConnectors) continue;
    // The side holes of the assembly, in the module frame (y = z_cad - hinge).
    double centre = 0;
    int count = 0;
    for (const auto& hole : cad::connectorHoles(geometry, cad::Part::Assembly))
      if (hole.face.starts_with("side")) {
        centre += hole.centre[2] - geometry.hingeHeight;
        ++count;
      }
    ASSERT_EQ(count, 8);
    EXPECT_NEAR(shape.connectorFaceCentre(Connector::Right)[1], centre / count * 1e-3, kTenthMm);
    EXPECT_NEAR(shape.connectorFaceCentre(Connector::Right)[0], geometry.side / 2 * 1e-3, kTenthMm);
  }
}

TEST(SimulatedModule, PrintedModulesWeighTheirPartsServoAndBoard) {
  for (const std::string name : {"futaba-s3003", "towerpro-sg90"}) {
    SCOPED_TRACE(name);
    const cad::ModuleRecipe recipe = cad::moduleRecipe(name);
    const cad::Servo servo = cad::loadServo(recipe.servo);
    const cad::Board board = cad::loadBoard(recipe.board);
    const ModuleShape& shape = cad::simulatedModule(name);
    const double printed = (recipe.lowerVolumeCm3 + recipe.upperVolumeCm3) * cad::kPlaDensity * recipe.infill;
    EXPECT_NEAR((shape.bodyMass + shape.headMass) * 1000, printed + servo.massGrams + board.massGrams, 1e-9);
    EXPECT_GT(shape.bodyMass, shape.headMass);  // the servo and the board are in the body half
  }
  // By hand, from the facts of the seed's CAD project (the servos' datasheet masses, PLA at
  // 1.24 g/cm³, a bare FR4 board at 1.85 g/cm³ of side² × thickness) and the volumes measured on
  // the printed parts' STL (hardware/modules.json; tests/cad checks them against fresh parts).
  const auto board = [](double sideMm, double thicknessMm) { return sideMm * sideMm * thicknessMm / 1000 * 1.85; };
  struct ByHand {
    const char* name;
    double lowerCm3, upperCm3, servoGrams, boardGrams;
  };
  for (const ByHand& m : {ByHand{"futaba-s3003", 25.2388, 30.7555, 37.2, board(52, 3)},
                          ByHand{"towerpro-sg90", 6.8998, 7.7798, 9.0, board(35, 1.6)}}) {
    SCOPED_TRACE(m.name);
    const ModuleShape& shape = cad::simulatedModule(m.name);
    EXPECT_NEAR(shape.bodyMass * 1000, m.lowerCm3 * 1.24 + m.servoGrams + m.boardGrams, 0.05);  // boards: 0.1 g
    EXPECT_NEAR(shape.headMass * 1000, m.upperCm3 * 1.24, 1e-6);
  }
  for (const std::string name : {"futaba-s3003", "towerpro-sg90"}) {
    SCOPED_TRACE(name);
    const ModuleShape& shape = cad::simulatedModule(name);
    const cad::Servo servo = cad::loadServo(cad::moduleRecipe(name).servo);
    EXPECT_DOUBLE_EQ(shape.servoTorque, servo.torqueNm);
    EXPECT_DOUBLE_EQ(shape.servoSpeed, std::numbers::pi / 3 / servo.secondsPer60Degrees);

    // The settings take the servo's values, and the model the masses.
    const SimulationSettings settings = withModule({}, name);
    EXPECT_DOUBLE_EQ(settings.torqueLimit, servo.torqueNm);
    const auto model = MujocoModel::build(loadRobotFile(kSource / "robots/kusanagi-2.xml").robot, settings);
    const mjModel* m = model->model();
    EXPECT_NEAR(m->body_mass[mj_name2id(m, mjOBJ_BODY, moduleBodyName(0).c_str())], shape.bodyMass, 1e-12);
    EXPECT_NEAR(m->body_mass[mj_name2id(m, mjOBJ_BODY, moduleHeadName(1).c_str())], shape.headMass, 1e-12);
  }
  // The small module is about a quarter of the standard one.
  const double standard = cad::simulatedModule("futaba-s3003").bodyMass + cad::simulatedModule("futaba-s3003").headMass;
  const double small = cad::simulatedModule("towerpro-sg90").bodyMass + cad::simulatedModule("towerpro-sg90").headMass;
  EXPECT_LT(small, standard / 3);
}

TEST(SimulatedModule, TheDefaultIsTheThesisModuleOfSpecSection2) {
  const SimulationSettings defaults;
  EXPECT_EQ(defaults.module.name, "thesis");
  EXPECT_EQ(defaults.module, cad::defaultModule());
  EXPECT_EQ(defaults.module.width, 0.055);
  EXPECT_EQ(defaults.module.height, 0.055);
  EXPECT_EQ(defaults.module.length, 0.0826);
  EXPECT_EQ(defaults.module.bodyMass, 0.025);
  EXPECT_EQ(defaults.module.headMass, 0.025);
  EXPECT_EQ(defaults.torqueLimit, 0.4);
  EXPECT_EQ(defaults.speedLimit, 4.5);
  EXPECT_EQ(defaults.module.connectorFaceCentre(Connector::Left)[1], 0.0826 / 4);
  EXPECT_EQ(withModule({}, "thesis"), defaults);
}

TEST(SimulatedModule, ARobotOnSideConnectorsCannotBeBuiltOfTheSmallModule) {
  const auto tripod = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  try {
    generateMjcf(*tripod, withModule({}, "towerpro-sg90"));
    FAIL() << "built the tripod of modules without side connectors";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("has no side connectors"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("multidof-7-tripod.xml:"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(generateMjcf(*tripod, withModule({}, "futaba-s3003")));
}

TEST(SimulatedModule, UnknownNamesListTheChoices) {
  try {
    cad::simulatedModule("futaba");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("thesis, futaba-s3003, towerpro-sg90"), std::string::npos) << e.what();
  }
}

TEST(SimulatedModule, ASettingsFileNamesItsModuleAndKeepsIt) {
  const SimulationSettings small = withModule({}, "towerpro-sg90");
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("hormodular-module-settings-" + std::to_string(::getpid()) + ".json");
  {
    std::FILE* out = std::fopen(file.c_str(), "w");
    const std::string text = settingsToJson(small);
    std::fwrite(text.data(), 1, text.size(), out);
    std::fclose(out);
  }
  EXPECT_EQ(readSettingsFile(file), small);
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace hormodular
