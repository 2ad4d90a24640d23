// SPDX-License-Identifier: GPL-3.0-or-later
// Each subcommand lives in its own file and registers itself on the CLI11 app.
#pragma once

#include <CLI/CLI.hpp>

#include "hormodular/error.hpp"

namespace hormodular::app {}

namespace hormodular::cli {

using namespace hormodular::app;  // the CLI is a face of the application layer (src/app)

void registerIdCommand(CLI::App& app);
void registerInspectCommand(CLI::App& app);
void registerSimulateCommand(CLI::App& app);
void registerDiscoverCommand(CLI::App& app);
void registerExportMjcfCommand(CLI::App& app);
void registerGenotypeToTableCommand(CLI::App& app);
void registerEvolveCommand(CLI::App& app);
// `evolve` in `hormodular --help` (the subcommand itself runs in hormodular-evolve).
inline constexpr const char* kEvolveSummary =
    "Evolve a gait in simulation (pagmo2): all cores, or many machines over MPI";
void registerStudyCommand(CLI::App& app);
inline constexpr const char* kStudySummary =
    "Run a study (a grid of evolution runs over seeds) into one SQLite database, and report it";
void registerEvolveBodyCommand(CLI::App& app);
inline constexpr const char* kEvolveBodySummary =
    "Evolve bodies and their gaits together (generational or MAP-Elites), and report such a run";
void registerEvolveRuleCommand(CLI::App& app);
inline constexpr const char* kEvolveRuleSummary =
    "Train one module rule (CMA-ES) that walks many bodies, tested on bodies it never saw";
void registerRenderCommand(CLI::App& app);
void registerPlotCommand(CLI::App& app);
void registerViewCommand(CLI::App& app);
void registerDriveCommand(CLI::App& app);
void registerBoardCommand(CLI::App& app);
void registerGenerateRobotCommand(CLI::App& app);
void registerModuleCadCommand(CLI::App& app);
void registerModuleFirmwareCommand(CLI::App& app);

// Notes and warnings go to stderr so that stdout stays machine-readable.
void printDiagnostics(const Diagnostics& diagnostics);

// Runs work(&notes) and prints the notes it gathered, also those gathered before an error.
template <class Work>
auto printingNotes(const Work& work) {
  Diagnostics notes;
  try {
    auto result = work(&notes);
    printDiagnostics(notes);
    return result;
  } catch (...) {
    printDiagnostics(notes);
    throw;
  }
}

}  // namespace hormodular::cli
