// SPDX-License-Identifier: GPL-3.0-or-later
// The printable module: derived dimensions, and the meshes OpenSCAD makes of them, probed.
#include "hormodular/cad/module_cad.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "hormodular/cad/hardware.hpp"
#include "hormodular/cad/mesh.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/error.hpp"
#include "required_tools.hpp"

namespace fs = std::filesystem;
using namespace hormodular;
using namespace hormodular::cad;

namespace {

struct Command {
  int status = 0;
  std::string output;
};

Command runCommand(const std::string& command) {
  Command result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) result.output += buffer;
  result.status = ::pclose(pipe);
  return result;
}

bool haveOpenscad() {
  return runCommand("command -v openscad").status == 0;
}

struct ModuleCase {
  std::string servo, board;
};
const ModuleCase kStandard{"futaba-s3003", "skymega"};
const ModuleCase kSmall{"towerpro-sg90", "small"};

// Both modules' parts and assemblies, generated once per test binary through the CLI.
class GeneratedModules : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!haveOpenscad()) return;
    folder_ = fs::temp_directory_path() / ("hormodular-module-cad-" + std::to_string(::getpid()));
    for (const auto& module : {kStandard, kSmall}) {
      const fs::path out = folder_ / module.servo;
      for (const char* part : {"both", "assembly"}) {
        const Command c = runCommand(std::string(HORMODULAR_BINARY) + " module-cad --json --servo " + module.servo +
                                     " --board " + module.board + " --part " + part + " -o " + out.string());
        ASSERT_EQ(c.status, 0) << c.output;
        reports_[module.servo + "/" + part] = c.output;
      }
      for (const char* part : {"lower", "upper", "assembly"})
        meshes_[module.servo + "/" + part] = readStl(out / (std::string(part) + ".stl"));
    }
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    if (!folder_.empty()) fs::remove_all(folder_, ignored);
  }
  void SetUp() override {
    if (!haveOpenscad()) SKIP_UNLESS_REQUIRED("openscad is not installed (./run deps installs it): mesh tests skipped");
  }
  static const Mesh& mesh(const ModuleCase& module, const std::string& part) {
    return meshes_.at(module.servo + "/" + part);
  }
  static fs::path stl(const ModuleCase& module, const std::string& part) {
    return folder_ / module.servo / (part + ".stl");
  }
  static inline fs::path folder_;
  static inline std::map<std::string, Mesh> meshes_;
  static inline std::map<std::string, std::string> reports_;
};

ModuleGeometry derive(const ModuleCase& module) {
  return deriveModule(loadServo(module.servo), loadBoard(module.board), "rounded");
}

// Distance from `centre` along `direction` to where the solid starts (the hole's wall).
double distanceToWall(const Mesh& mesh, const Vec3& centre, const Vec3& direction, double maximum) {
  auto at = [&](double r) {
    return Vec3{centre[0] + r * direction[0], centre[1] + r * direction[1], centre[2] + r * direction[2]};
  };
  double empty = 0, solid = maximum;
  if (mesh.contains(at(empty)) || !mesh.contains(at(solid))) return std::nan("");
  for (int step = 0; step < 30; ++step) {
    const double middle = (empty + solid) / 2;
    (mesh.contains(at(middle)) ? solid : empty) = middle;
  }
  return (empty + solid) / 2;
}

struct MeasuredHole {
  Vec3 centre;
  double diameter = 0;
};

// The hole's centre and diameter, measured along the two directions in the face's plane.
std::optional<MeasuredHole> measureHole(const Mesh& mesh, const ConnectorHole& hole) {
  const bool alongZ = hole.axis[2] != 0;
  const Vec3 u = alongZ ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 v = alongZ ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
  MeasuredHole measured{hole.centre, 0};
  double diameters = 0;
  for (const Vec3& d : {u, v}) {
    const double plus = distanceToWall(mesh, hole.centre, d, 3);
    const double minus = distanceToWall(mesh, hole.centre, {-d[0], -d[1], -d[2]}, 3);
    if (std::isnan(plus) || std::isnan(minus)) return std::nullopt;
    for (int axis = 0; axis < 3; ++axis) measured.centre[axis] += d[axis] * (plus - minus) / 2;
    diameters += plus + minus;
  }
  measured.diameter = diameters / 2;
  return measured;
}

double distance(const Vec3& a, const Vec3& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

}  // namespace

TEST(ModuleGeometry, FollowsTheModuleRules) {
  const ModuleGeometry standard = derive(kStandard);
  EXPECT_DOUBLE_EQ(standard.side, 55);
  EXPECT_NEAR(standard.assembledHeight, 82.6, 0.05);
  EXPECT_NEAR(standard.plateThickness, 4 * 37.7 / 39.5, 1e-9);
  EXPECT_TRUE(standard.sideConnectors);
  const ModuleGeometry small = derive(kSmall);
  EXPECT_DOUBLE_EQ(small.side, 38);
  EXPECT_NEAR(small.partHeight, 36.5, 0.5);
  // The small module's ears are too short for the 30 mm side pattern.
  EXPECT_FALSE(small.sideConnectors);
}

TEST(ModuleGeometry, RejectsUnknownHornsAndServosTooBigForTheBoard) {
  EXPECT_THROW(deriveModule(loadServo("futaba-s3003"), loadBoard("skymega"), "8"), Error);
  EXPECT_THROW(deriveModule(loadServo("futaba-s3003"), loadBoard("small"), "rounded"), Error);
  EXPECT_THROW(loadServo("no-such-servo"), Error);
}

TEST(HardwareFiles, BadFilesNameTheOriginAndTheField) {
  try {
    parseBoard(R"({"name": "b", "thickness": 1, "side": 40, "drill_diameter": 3, "mass_g": 2})", "my-board.json");
    FAIL() << "a board without drill_spacing was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "my-board.json: missing field \"drill_spacing\"");
  }
  EXPECT_THROW(parseServo("{", "broken.json"), Error);
}

TEST(HardwareFiles, CompiledInDefaultsMatchTheFilesInTheRepository) {
  for (const auto& name : builtinServoNames()) {
    const Servo builtin = loadServo(name);
    const Servo file = loadServo(std::string(HORMODULAR_SOURCE_DIR) + "/hardware/servos/" + name + ".json");
    EXPECT_EQ(builtin.name, name);
    EXPECT_EQ(file.height, builtin.height);
    EXPECT_EQ(file.horns.size(), builtin.horns.size());
  }
  for (const auto& name : builtinBoardNames())
    EXPECT_EQ(loadBoard(name).side,
              loadBoard(std::string(HORMODULAR_SOURCE_DIR) + "/hardware/boards/" + name + ".json").side);
}

TEST_F(GeneratedModules, EveryPartIsAClosedManifoldWithPositiveVolume) {
  for (const auto& module : {kStandard, kSmall})
    for (const char* part : {"lower", "upper", "assembly"}) {
      SCOPED_TRACE(module.servo + " " + part);
      const Mesh& m = mesh(module, part);
      EXPECT_GT(m.triangles.size(), 100u);
      EXPECT_EQ(m.badEdgeCount(), 0u);
      EXPECT_GT(m.volume(), 1000.0);  // mm³
      if (!hormodular::testing::toolForCheck("admesh", "admesh's report of the mesh")) continue;
      const Command admesh = runCommand("admesh " + stl(module, part).string());
      ASSERT_EQ(admesh.status, 0) << admesh.output;
      for (const char* clean :
           {"Facets with 1 disconnected edge  :     0                   0", "Backwards edges       :     0",
            "Normals fixed         :     0", "Degenerate facets     :     0"})
        EXPECT_NE(admesh.output.find(clean), std::string::npos) << "admesh: expected \"" << clean << "\" in\n"
                                                                << admesh.output;
      // One solid per printed part; the assembly is the two parts, apart.
      const std::string parts =
          std::string("Number of parts       :     ") + (part == std::string("assembly") ? "2" : "1");
      EXPECT_NE(admesh.output.find(parts), std::string::npos) << admesh.output;
    }
}

TEST_F(GeneratedModules, StandardModuleMeasures55By55By82Point6) {
  const auto assembly = mesh(kStandard, "assembly").bounds().size();
  EXPECT_NEAR(assembly[0], 55, 0.5);
  EXPECT_NEAR(assembly[1], 55, 0.5);
  EXPECT_NEAR(assembly[2], 82.6, 0.5);
  for (const char* part : {"lower", "upper"}) {
    SCOPED_TRACE(part);
    const auto box = mesh(kStandard, part).bounds();
    EXPECT_NEAR(box.size()[0], 55, 0.5);
    EXPECT_NEAR(box.size()[1], 55, 0.5);
    EXPECT_NEAR(box.size()[2], 60, 1.5);
    EXPECT_NEAR(box.min[2], 0, 1e-6);  // laid flat on the bed
  }
}

TEST_F(GeneratedModules, SmallModuleCrossSectionIs38By38) {
  for (const char* part : {"lower", "upper", "assembly"}) {
    SCOPED_TRACE(part);
    const auto size = mesh(kSmall, part).bounds().size();
    EXPECT_NEAR(size[0], 38, 0.5);
    EXPECT_NEAR(size[1], 38, 0.5);
  }
  EXPECT_NEAR(mesh(kSmall, "lower").bounds().size()[2], 36.5, 1.0);
}

TEST_F(GeneratedModules, ConnectorPatternIsOnEveryConnectorFace) {
  for (const auto& module : {kStandard, kSmall}) {
    const ModuleGeometry geometry = derive(module);
    for (const auto& [part, partEnum] :
         {std::pair{"lower", Part::Lower}, std::pair{"upper", Part::Upper}, std::pair{"assembly", Part::Assembly}}) {
      std::map<std::string, std::vector<MeasuredHole>> faces;
      for (const ConnectorHole& hole : connectorHoles(geometry, partEnum)) {
        SCOPED_TRACE(module.servo + " " + part + " " + hole.face);
        const auto measured = measureHole(mesh(module, part), hole);
        ASSERT_TRUE(measured) << "no hole with a wall around it at the expected place";
        EXPECT_NEAR(measured->diameter, 3.0, 0.15);
        faces[hole.face].push_back(*measured);
      }
      const std::size_t expectedFaces =
          partEnum == Part::Lower ? 1 : (geometry.sideConnectors ? 3 : 1) + (partEnum == Part::Assembly);
      EXPECT_EQ(faces.size(), expectedFaces) << module.servo << " " << part;
      for (const auto& [face, holes] : faces) {
        SCOPED_TRACE(module.servo + " " + part + " " + face);
        ASSERT_EQ(holes.size(), 4u);
        // A 30 mm square: each hole 30 mm from two others and 30·√2 from the fourth.
        for (std::size_t i = 0; i < 4; ++i) {
          std::vector<double> d;
          for (std::size_t j = 0; j < 4; ++j)
            if (j != i) d.push_back(distance(holes[i].centre, holes[j].centre));
          std::sort(d.begin(), d.end());
          EXPECT_NEAR(d[0], 30, 0.1);
          EXPECT_NEAR(d[1], 30, 0.1);
          EXPECT_NEAR(d[2], 30 * std::sqrt(2.0), 0.1);
        }
      }
    }
  }
  // The standard module has its two side connectors.
  EXPECT_TRUE(derive(kStandard).sideConnectors);
}

TEST_F(GeneratedModules, JsonReportsVolumesMassesAndBoxes) {
  const auto report = nlohmann::json::parse(reports_.at("futaba-s3003/both"));
  const double lower = report["parts"]["lower"]["volume_cm3"].get<double>();
  const double upper = report["parts"]["upper"]["volume_cm3"].get<double>();
  EXPECT_NEAR(lower, mesh(kStandard, "lower").volume() / 1000, 1e-6);
  EXPECT_NEAR(report["module_mass_g"].get<double>(), (lower + upper) * 1.24 + 37.2 + 15.0, 1e-6);
  EXPECT_NEAR(report["parts"]["upper"]["bounding_box"]["size_mm"][2].get<double>(), 60, 1.5);
}

// The simulated modules come from these very parts: their boxes are the assembly's bounding box
// (to 0.1 mm), their masses the printed volumes recorded in hardware/modules.json.
TEST_F(GeneratedModules, SimulatedModulesAreThePrintedOnes) {
  for (const auto& module : {kStandard, kSmall}) {
    SCOPED_TRACE(module.servo);
    const ModuleShape& shape = simulatedModule(module.servo);
    const ModuleRecipe recipe = moduleRecipe(module.servo);
    EXPECT_EQ(recipe.board, module.board);
    const auto assembly = mesh(module, "assembly").bounds().size();
    EXPECT_NEAR(shape.width * 1000, assembly[0], 0.05 + 1e-3);
    EXPECT_NEAR(shape.height * 1000, assembly[1], 0.05 + 1e-3);
    EXPECT_NEAR(shape.length * 1000, assembly[2], 0.05 + 1e-3);
    EXPECT_NEAR(recipe.lowerVolumeCm3, mesh(module, "lower").volume() / 1000, 1e-4);
    EXPECT_NEAR(recipe.upperVolumeCm3, mesh(module, "upper").volume() / 1000, 1e-4);
    const auto report = nlohmann::json::parse(reports_.at(module.servo + "/both"));
    EXPECT_NEAR((shape.bodyMass + shape.headMass) * 1000, report["module_mass_g"].get<double>(), 0.01);
  }
}
