// SPDX-License-Identifier: GPL-3.0-or-later
#include <iostream>

#include "cli/commands.hpp"
#include "hormodular/files.hpp"
#include "hormodular/evolve/gait_problem.hpp"
#include "hormodular/hormones/keyed_gait.hpp"
#include "hormodular/hormones/protocol.hpp"

namespace hormodular::cli {

void registerGenotypeToTableCommand(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "genotype-to-table", "Write a genotype as a gait table keyed for the hormone controller (the seed's vectorToTable.m)");
  struct Args {
    std::string genotype, robot, output, bounds;
    bool normalized = false;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("genotype", args->genotype, "Genotype file (one \"A O Phi\" line per module, then f)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("robot", args->robot, "Robot file (XML)")->required();
  sub->add_option("-o,--output", args->output, "Gait folder to write T<id>.txt and frequencies.txt into")->required();
  sub->add_flag("--normalized", args->normalized, "The genotype holds the seed's normalised genes in [-1, 1]");
  sub->add_option("--bounds", args->bounds,
                  "Bounds the normalised genes map onto, e.g. A=0:80,O=-45:45,PHI=0:360,F=0:1.5 (defaults A=0:60,O=-15:15)");
  sub->callback([args] {
    const LoadedRobot loaded = loadRobotFile(args->robot);
    printDiagnostics(loaded.notes);
    Diagnostics notes;
    if (!args->bounds.empty() && !args->normalized) throw Error("--bounds only applies to --normalized genotypes");
    Genotype genotype = readGenotype(args->genotype, loaded.robot->moduleCount(), &notes, !args->normalized);
    if (args->normalized) genotype = denormalizeGenotype(genotype, GenotypeBounds::parse(args->bounds));
    printDiagnostics(notes);
    const KeyedGait gait = keyGenotype(loaded.robot, genotype);
    for (const auto& output : {gaitTablePath(args->output, gait.configurationId), frequencyTablePath(args->output)})
      refuseOutputOverInput(output, {args->genotype, args->robot});
    writeKeyedGait(gait, args->output);
    std::cout << "wrote " << args->output << "/T" << gait.configurationId << ".txt ("
              << protocol::configurationName(gait.configurationId) << ", " << gait.table.rows().size()
              << " keys) and frequencies.txt (f = " << gait.frequency << " Hz)\n";
  });
}

}  // namespace hormodular::cli
