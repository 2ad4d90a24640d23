// SPDX-License-Identifier: GPL-3.0-or-later
#include <iostream>

#include "cli/commands.hpp"
#include "cli/number_option.hpp"
#include "cli/run_options.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/evolve/gait_problem.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/keyed_gait.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/topology/module_overlap.hpp"

namespace hormodular::cli {

void registerGenotypeToTableCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("genotype-to-table",
                                 "Write a genotype as a gait table keyed for the hormone "
                                 "controller (the seed's vectorToTable.m)");
  struct Args {
    std::string genotype, robot, output, bounds, protocol, gaitModel;
    bool normalized = false;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("genotype", args->genotype, "Genotype file (one \"A O Phi\" line per module, then f)")
      ->required()
      ->check(existingFile());
  sub->add_option("robot", args->robot, "Robot file (XML)")->required();
  sub->add_option("-o,--output", args->output,
                  "Gait folder to write into (thesis: T<id>.txt, frequencies.txt; tree: index.txt "
                  "and a table)")
      ->required();
  sub->add_option("--protocol", args->protocol,
                  "Key the table for this protocol: thesis or tree (default: what the folder "
                  "holds; tree for a new one)");
  sub->add_option("--gait-model", args->gaitModel,
                  "The genotype's gait model: sinusoid (rows A O Phi) or cpg (rows A O Phi K); default: what the "
                  "folder records, else sinusoid. The folder records it");
  sub->add_flag("--normalized", args->normalized,
                "The genotype holds the seed's normalised genes in [-1, 1], as one vector (spaces, "
                "commas or lines)");
  sub->add_option("--bounds", args->bounds,
                  "Bounds the normalised genes map onto, e.g. A=0:80,O=-45:45,PHI=0:360,F=0:1.5 "
                  "(defaults A=0:60,O=-15:15)");
  sub->callback([args] {
    const LoadedRobot loaded = loadRobotFile(args->robot);
    requireModulesApart(*loaded.robot, cad::defaultModule());
    printDiagnostics(loaded.notes);
    Diagnostics notes;
    if (!args->bounds.empty() && !args->normalized) throw Error("--bounds only applies to --normalized genotypes");
    const auto& models = gaitModels();
    if (!args->gaitModel.empty() && !models.contains(args->gaitModel))
      throw Error("--gait-model: \"" + args->gaitModel + "\" is not a gait model (" + models.namesText() + ")");
    const GaitModelPtr model =
        models.get(args->gaitModel.empty() ? gaitFolderModel(args->output, models) : args->gaitModel);
    if (args->normalized && !model->extraColumns().empty())
      throw Error("--normalized reads the seed's vectors of sinusoid genes; give a " + model->name() +
                  " genotype as rows (" + gaitTableColumnsText(*model).substr(3) + ")");
    const Genotype genotype =
        args->normalized
            ? denormalizeGenotype(
                  parseGeneVector(readTextFile(args->genotype), args->genotype, loaded.robot->moduleCount()),
                  GenotypeBounds::parse(args->bounds), args->genotype)
            : readGenotype(args->genotype, loaded.robot->moduleCount(), &notes, true, std::nullopt, *model);
    printDiagnostics(notes);
    const Protocol protocol = chooseProtocol(args->protocol, std::filesystem::path(args->output));
    KeyedGait gait = keyGenotype(loaded.robot, genotype, protocol);
    gait.model = model;
    for (const auto& output : keyedGaitOutputs(gait, args->output))
      hormodular::refuseOutputOverInput(output, {args->genotype, args->robot});
    writeKeyedGait(gait, args->output);
    if (!protocol.usesIndex())
      std::cout << "wrote " << args->output << "/T" << gait.configuration << ".txt ("
                << configurationText(protocol, gait.configuration) << ", " << gait.table.rows().size()
                << " keys) and frequencies.txt (f = " << gait.frequency << " Hz)\n";
    else
      std::cout << "wrote " << args->output << "/" << kTreeIndexFile << " (configuration "
                << signatureText(gait.configuration) << ", " << loaded.robot->name() << ", " << gait.table.rows().size()
                << " keys, f = " << gait.frequency << " Hz) and its table\n";
  });
}

}  // namespace hormodular::cli
