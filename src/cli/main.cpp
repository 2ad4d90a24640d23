// SPDX-License-Identifier: GPL-3.0-or-later
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string_view>
#include <vector>

#include "cli/cli_main.hpp"
#include "cli/commands.hpp"

namespace {

// `evolve` and `study` are their own program, hormodular-evolve, beside this one (the build tree) or in
// ../libexec/hormodular (installed): pagmo and MPI take 35 MiB when loaded, which no other
// subcommand needs. It gets this command line as it is.
int runEvolve(char** argv) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const auto dir = self.parent_path();
  for (const auto& program :
       {dir / "hormodular-evolve", dir.parent_path() / "libexec" / "hormodular" / "hormodular-evolve"})
    if (::access(program.c_str(), X_OK) == 0) {
      ::execv(program.c_str(), argv);
      std::cerr << "error: " << program.string() << ": " << std::strerror(errno) << "\n";
      return 1;
    }
  std::cerr << "error: hormodular-evolve (which runs `hormodular evolve`) is neither beside " << self.string()
            << " nor in " << (dir.parent_path() / "libexec" / "hormodular").string() << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  auto taken = hormodular::cli::takePluginArguments(argc, argv);
  const int rest = static_cast<int>(taken.rest.size()) - 1;
  if (rest >= 2 &&
      (std::string_view(taken.rest[1]) == "evolve" || std::string_view(taken.rest[1]) == "study" ||
       std::string_view(taken.rest[1]) == "evolve-body" || std::string_view(taken.rest[1]) == "evolve-rule"))
    return runEvolve(argv);  // with its --plugin options: hormodular-evolve loads them
  if (!taken.error.empty()) {
    std::cerr << "error: " << taken.error << "\n";
    return 1;
  }
  if (!hormodular::cli::loadPlugins(taken.plugins)) return 1;
  CLI::App app{"hormodular: evolve, discover and drive gaits of modular robots"};
  hormodular::cli::prepareApp(app);
  hormodular::cli::registerIdCommand(app);
  hormodular::cli::registerInspectCommand(app);
  hormodular::cli::registerSimulateCommand(app);
  hormodular::cli::registerDiscoverCommand(app);
  hormodular::cli::registerExportMjcfCommand(app);
  hormodular::cli::registerGenotypeToTableCommand(app);
  app.add_subcommand("evolve", hormodular::cli::kEvolveSummary);           // listed here, run by hormodular-evolve
  app.add_subcommand("study", hormodular::cli::kStudySummary);             // likewise
  app.add_subcommand("evolve-body", hormodular::cli::kEvolveBodySummary);  // likewise
  app.add_subcommand("evolve-rule", hormodular::cli::kEvolveRuleSummary);  // likewise
  hormodular::cli::registerRenderCommand(app);
  hormodular::cli::registerPlotCommand(app);
  hormodular::cli::registerViewCommand(app);
  hormodular::cli::registerDriveCommand(app);
  hormodular::cli::registerBoardCommand(app);
  hormodular::cli::registerGenerateRobotCommand(app);
  hormodular::cli::registerModuleCadCommand(app);
  hormodular::cli::registerModuleFirmwareCommand(app);
  return hormodular::cli::runCommandLine(app, rest, taken.rest.data());
}
