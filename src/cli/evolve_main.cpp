// SPDX-License-Identifier: GPL-3.0-or-later
// hormodular-evolve: `hormodular evolve` and `hormodular study`, in a program of its own so that the other subcommands
// never load pagmo and MPI (hormodular execs this one with its command line).
#include "cli/cli_main.hpp"
#include "cli/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"hormodular: evolve, discover and drive gaits of modular robots"};
  hormodular::cli::prepareApp(app);
  hormodular::cli::registerEvolveCommand(app);
  hormodular::cli::registerStudyCommand(app);
  return hormodular::cli::runCommandLine(app, argc, argv);
}
