// SPDX-License-Identifier: GPL-3.0-or-later
#include <filesystem>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/run_options.hpp"
#include "hormodular/files.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "hormodular/sim/terrain.hpp"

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
    const SimulationSettings settings = args->sim.resolve();
    const auto model = MujocoModel::build(loaded.robot, settings, writtenModelContactCapacity(*loaded.robot));
    // Robots that nest deeper than one XML file allows come with parts beside the file, named after it.
    const std::filesystem::path target(args->output);
    const Mjcf mjcf = generateMjcf(*loaded.robot, settings, model->capacity(), target.stem().string());
    // A height field terrain comes as a binary file beside the model, named after it too.
    const size_t files = mjcf.parts.size() + mjcf.assets.size();
    if (files > 0 && output.isStream())
      throw Error({args->output, 0}, "this robot's model comes in " + std::to_string(files + 1) +
                                         " files: write it to a file, not a stream");
    // The files beside the model are outputs too: each is checked, against the inputs and the model,
    // before anything is written.
    std::vector<std::filesystem::path> inputs{args->robot, args->sim.settingsFile};
    if (!settings.terrain.file.empty()) inputs.push_back(settings.terrain.file);
    refuseOutputOverInput(args->output, inputs);
    if (!output.isStream()) inputs.push_back(args->output);
    std::vector<std::pair<OutputFile, const std::string*>> beside;
    for (const auto* files : {&mjcf.parts, &mjcf.assets})
      for (const auto& file : *files) {
        const std::filesystem::path path = target.parent_path() / file.fileName;
        refuseOutputOverInput(path, inputs);
        beside.emplace_back(OutputFile(path), &file.text);
      }
    for (auto& [file, text] : beside) file.write(*text);
    output.write(mjcf.main);
    std::cerr << "wrote " << args->output << " (" << loaded.robot->moduleCount() << " modules";
    if (!mjcf.parts.empty()) std::cerr << ", and " << mjcf.parts.size() << " included part(s) beside it";
    for (const auto& asset : mjcf.assets) std::cerr << ", and " << asset.fileName << " beside it";
    std::cerr << ")\n";
  });
}

}  // namespace hormodular::cli
