// SPDX-License-Identifier: GPL-3.0-or-later
// hormodular-evolve: `hormodular evolve`, `hormodular study` and `hormodular evolve-body` and `evolve-rule`, in a
// program of its own so that the other subcommands never load pagmo and MPI (hormodular execs this one with its command
// line).
#include <iostream>

#include "cli/cli_main.hpp"
#include "cli/commands.hpp"

int main(int argc, char** argv) {
  auto taken = hormodular::cli::takePluginArguments(argc, argv);
  if (!taken.error.empty()) {
    std::cerr << "error: " << taken.error << "\n";
    return 1;
  }
  if (!hormodular::cli::loadPlugins(taken.plugins)) return 1;
  CLI::App app{"hormodular: evolve, discover and drive gaits of modular robots"};
  hormodular::cli::prepareApp(app);
  hormodular::cli::registerEvolveCommand(app);
  hormodular::cli::registerStudyCommand(app);
  hormodular::cli::registerEvolveBodyCommand(app);
  hormodular::cli::registerEvolveRuleCommand(app);
  return hormodular::cli::runCommandLine(app, static_cast<int>(taken.rest.size()) - 1, taken.rest.data());
}
