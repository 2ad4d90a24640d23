// SPDX-License-Identifier: GPL-3.0-or-later
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/commands.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular::cli {

namespace {

nlohmann::json toJson(const RobotDescription& robot) {
  nlohmann::json modules = nlohmann::json::array();
  for (const auto& m : robot.modules()) {
    nlohmann::json connections = nlohmann::json::array();
    for (const auto& c : m.connections)
      if (c)
        connections.push_back({{"connector", name(c->local)},
                               {"module", c->module},
                               {"remote_connector", name(c->remote)},
                               {"rotation", c->rotation}});
    modules.push_back({{"index", m.index},
                       {"local_id", m.localId.value()},
                       {"orientation", {m.orientation.roll, m.orientation.pitch, m.orientation.yaw}},
                       {"used_connectors", m.usedConnectors()},
                       {"connections", connections}});
  }
  return {{"name", robot.name()}, {"modules", modules}};
}

void printTable(const RobotDescription& robot) {
  std::cout << robot.name() << " (" << robot.sourceFile() << "): " << robot.moduleCount() << " modules\n\n";
  std::cout << std::left << std::setw(7) << "module" << std::setw(14) << "orientation" << std::setw(10)
            << "local ID" << std::setw(6) << "used" << "connections (local -> module:remote rotation)\n";
  for (const auto& m : robot.modules()) {
    std::ostringstream links;
    bool first = true;
    for (const auto& c : m.connections) {
      if (!c) continue;
      links << (first ? "" : ", ") << name(c->local) << " -> " << c->module << ":" << name(c->remote) << " r"
            << c->rotation;
      first = false;
    }
    std::cout << std::left << std::setw(7) << m.index << std::setw(14) << m.orientation.toString()
              << std::setw(10) << m.localId.value() << std::setw(6) << m.usedConnectors() << links.str() << "\n";
  }
}

}  // namespace

void registerInspectCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("inspect", "Load and validate a robot file; show modules, connections and local IDs");
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  sub->add_option("robot", *file, "Robot file (XML)")->required();
  sub->add_flag("--json", *json, "Print one JSON object instead of a table");
  sub->callback([file, json] {
    const LoadedRobot loaded = loadRobotFile(*file);
    printDiagnostics(loaded.notes);
    if (*json)
      std::cout << toJson(*loaded.robot).dump(2) << "\n";
    else
      printTable(*loaded.robot);
  });
}

}  // namespace hormodular::cli
