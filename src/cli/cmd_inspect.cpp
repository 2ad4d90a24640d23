// SPDX-License-Identifier: GPL-3.0-or-later
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/robot_json.hpp"
#include "cli/commands.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/files.hpp"
#include "hormodular/topology/module_overlap.hpp"
#include "hormodular/topology/robot_description.hpp"
#include "hormodular/topology/robot_writer.hpp"

namespace hormodular::cli {

namespace {

void printTable(const RobotDescription& robot) {
  std::cout << robot.name() << " (" << robot.sourceFile() << "): " << robot.moduleCount() << " modules\n\n";
  std::cout << std::left << std::setw(7) << "module" << std::setw(14) << "orientation" << std::setw(10) << "local ID"
            << std::setw(6) << "used"
            << "connections (local -> module:remote rotation)\n";
  for (const auto& m : robot.modules()) {
    std::ostringstream links;
    bool first = true;
    for (const auto& c : m.connections) {
      if (!c) continue;
      links << (first ? "" : ", ") << name(c->local) << " -> " << c->module << ":" << name(c->remote) << " r"
            << c->rotation;
      first = false;
    }
    std::cout << std::left << std::setw(7) << m.index << std::setw(14) << m.orientation.toString() << std::setw(10)
              << m.localId.value() << std::setw(6) << m.usedConnectors() << links.str() << "\n";
  }
}

}  // namespace

void registerInspectCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("inspect", "Load and validate a robot file; show modules, connections and local IDs");
  struct Args {
    std::string robot, output;
    bool json = false, complete = false;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("robot", args->robot, "Robot file (XML)")->required();
  auto* json = sub->add_flag("--json", args->json, "Print one JSON object instead of a table");
  auto* complete = sub->add_flag("--complete", args->complete,
                                 "Print the robot file with every module orientation and every connection "
                                 "rotation (both sides) filled in")
                       ->excludes(json);
  sub->add_option("-o,--output", args->output,
                  "With --complete: write the completed file here (atomically) instead of stdout")
      ->needs(complete);
  sub->callback([args] {
    const LoadedRobot loaded = loadRobotFile(args->robot);
    requireModulesApart(*loaded.robot, cad::defaultModule());
    printDiagnostics(loaded.notes);
    if (args->complete) {
      const std::string comment =
          "Completed by hormodular inspect from " + args->robot + ": every orientation and rotation filled in";
      if (args->output.empty()) {
        std::cout << robotXml(*loaded.robot, {std::filesystem::current_path(), comment});
        return;
      }
      const std::filesystem::path output = args->output;
      std::error_code ignored;
      if (std::filesystem::equivalent(args->robot, output, ignored) ||
          std::filesystem::weakly_canonical(args->robot, ignored) == std::filesystem::weakly_canonical(output, ignored))
        throw Error({args->output, 0}, "-o names the robot file being completed; write the completed file elsewhere");
      writeFileAtomically(output, robotXml(*loaded.robot, {output.parent_path(), comment}));
      std::cerr << "wrote " << args->output << " (" << loaded.robot->moduleCount() << " modules, every orientation "
                << "and rotation filled in)\n";
    } else if (args->json) {
      std::cout << robotJson(*loaded.robot).dump(2) << "\n";
    } else {
      printTable(*loaded.robot);
    }
  });
}

}  // namespace hormodular::cli
