// SPDX-License-Identifier: GPL-3.0-or-later
#include <iostream>

#include "cli/commands.hpp"
#include "cli/sim_options.hpp"
#include "hormodular/files.hpp"
#include "hormodular/sim/mujoco_backend.hpp"

namespace hormodular::cli {

void registerExportMjcfCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("export-mjcf", "Write the MuJoCo model generated from a robot file");
  sub->footer("Open the result in MuJoCo's viewer: mujoco-simulate robot.xml");
  struct Args {
    std::string robot, output;
    SimulationCli sim;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("robot", args->robot, "Robot file (XML)")->required();
  sub->add_option("-o,--output", args->output, "MJCF file to write (- for standard output)")->required();
  args->sim.addTo(sub);
  sub->callback([args] {
    OutputFile output(args->output, true);
    refuseOutputOverInput(args->output, {args->robot, args->sim.settingsFile});
    const LoadedRobot loaded = loadRobotFile(args->robot);
    printDiagnostics(loaded.notes);
    // Compiling it first means a model MuJoCo rejects is reported, not written.
    const auto model = MujocoModel::build(loaded.robot, args->sim.resolve());
    output.write(model->mjcf());
    std::cerr << "wrote " << args->output << " (" << loaded.robot->moduleCount() << " modules)\n";
  });
}

}  // namespace hormodular::cli
