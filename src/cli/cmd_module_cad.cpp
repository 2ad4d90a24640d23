// SPDX-License-Identifier: GPL-3.0-or-later
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/number_option.hpp"
#include "hormodular/cad/mesh.hpp"
#include "hormodular/cad/module_cad.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/cad/openscad.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using cad::kPlaDensity;

struct ModuleCadArgs {
  std::string servo = "futaba-s3003";
  std::string board = "skymega";
  std::string horn = "rounded";
  std::string part = "both";
  bool withServo = false;
  bool json = false;
  double infill = 1.0;
  std::string output;
};

json box(const cad::BoundingBox& b) {
  const auto size = b.size();
  return {{"min_mm", b.min}, {"max_mm", b.max}, {"size_mm", size}};
}

void run(const ModuleCadArgs& args) {
  std::vector<cad::Part> parts;
  if (args.part == "lower")
    parts = {cad::Part::Lower};
  else if (args.part == "upper")
    parts = {cad::Part::Upper};
  else if (args.part == "both")
    parts = {cad::Part::Lower, cad::Part::Upper};
  else if (args.part == "assembly")
    parts = {cad::Part::Assembly};
  else
    throw Error("--part: lower, upper, both or assembly, not \"" + args.part + "\"");
  if (args.withServo && args.part != "assembly")
    throw Error("--with-servo shows the servo in the assembly: use it with --part assembly");

  const cad::ModuleGeometry module =
      cad::deriveModule(cad::loadServo(args.servo), cad::loadBoard(args.board), args.horn);

  const fs::path folder = args.output;
  if (fs::exists(folder) && !fs::is_directory(folder)) throw Error({folder.string(), 0}, "exists and is not a folder");
  fs::create_directories(folder);
  const auto openscad = cad::findOpenscad();
  if (!openscad)
    std::cerr << "note: openscad is not installed: writing the .scad sources only (apt-get install "
                 "openscad)\n";

  json report{{"servo", module.servo.name},
              {"board", module.board.name},
              {"horn", module.hornName},
              {"side_mm", module.side},
              {"assembled_height_mm", module.assembledHeight},
              {"hinge_height_mm", module.hingeHeight},
              {"side_connectors", module.sideConnectors},
              {"pla_density_g_cm3", kPlaDensity},
              {"infill", args.infill},
              {"servo_mass_g", module.servo.massGrams},
              {"board_mass_g", module.board.massGrams},
              {"parts", json::object()}};
  double printedVolume = 0;
  bool allMeasured = true;
  for (const cad::Part part : parts) {
    const std::string name = cad::partName(part) + (args.withServo ? "-with-servo" : "");
    const fs::path scad = folder / (name + ".scad");
    writeFileAtomically(scad, cad::moduleScad(module, part, args.withServo));
    json entry{{"scad", scad.string()}};
    if (!args.json) std::cout << scad.string() << "\n";
    if (openscad) {
      const fs::path stl = folder / (name + ".stl");
      cad::renderStl(*openscad, scad, stl);
      const cad::Mesh mesh = cad::readStl(stl);
      const double volumeCm3 = mesh.volume() / 1000;
      entry["stl"] = stl.string();
      entry["triangles"] = mesh.triangles.size();
      entry["volume_cm3"] = volumeCm3;
      entry["bounding_box"] = box(mesh.bounds());
      if (!args.withServo) {
        entry["printed_mass_g"] = volumeCm3 * kPlaDensity * args.infill;
        printedVolume += volumeCm3;
      }
      if (!args.json) std::cout << stl.string() << "\n";
    } else {
      allMeasured = false;
    }
    report["parts"][name] = entry;
  }
  const bool wholeModule = args.part == "both" || (args.part == "assembly" && !args.withServo);
  if (wholeModule && allMeasured) {
    const double printed = printedVolume * kPlaDensity * args.infill;
    report["printed_mass_g"] = printed;
    report["module_mass_g"] = printed + module.servo.massGrams + module.board.massGrams;
  }
  if (args.json) std::cout << report.dump(2) << "\n";
}

}  // namespace

void registerModuleCadCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("module-cad", "Write the printable REPY-2.1 module (OpenSCAD sources and STL files)");
  auto args = std::make_shared<ModuleCadArgs>();
  sub->add_option("--servo", args->servo, "futaba-s3003, towerpro-sg90, or a servo .json file")->capture_default_str();
  sub->add_option("--board", args->board, "skymega, small, or a board .json file")->capture_default_str();
  sub->add_option("--horn", args->horn, "Servo horn the upper part is seated for: rounded, 2, 4 or 6 (arms)")
      ->capture_default_str();
  sub->add_option("--part", args->part, "lower, upper, both (laid flat for printing) or assembly")
      ->capture_default_str();
  sub->add_flag("--with-servo", args->withServo, "Show the servo and horn in the assembly");
  sub->add_flag("--json", args->json, "Print volumes, masses and bounding boxes per part as JSON");
  addNumberOption(sub, "--infill", args->infill, NumberRule::positive(1),
                  "Printed fraction of each part's volume, for the masses (e.g. 0.3)")
      ->capture_default_str();
  sub->add_option("-o,--output", args->output, "Folder for the .scad and .stl files (created if missing)")->required();
  sub->footer(
      "Without openscad on PATH only the .scad sources are written. Files are replaced "
      "atomically;\n"
      "nothing else in the folder is touched. Standard module: --servo futaba-s3003 --board "
      "skymega;\n"
      "small module: --servo towerpro-sg90 --board small.");
  sub->callback([args] { run(*args); });
}

}  // namespace hormodular::cli
