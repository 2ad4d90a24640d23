// SPDX-License-Identifier: GPL-3.0-or-later
// What both programs of the CLI share — `hormodular` and `hormodular-evolve`, which runs
// `hormodular evolve` so that the other subcommands never load pagmo and MPI: parsing the command
// line with our errors' form and exit codes.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace hormodular::cli {

// Thrown once a command has printed its error itself (rank 0 of an MPI job, before it releases the
// workers): exit code 1 and nothing more printed.
struct ErrorAlreadyReported {};

// The command line with its leading `--plugin FILE` options (before the subcommand) taken out.
struct PluginArguments {
  std::vector<std::string> plugins;
  std::vector<char*> rest;  // argv without them, null-terminated
  std::string error;        // "--plugin: needs a file after it"
};
PluginArguments takePluginArguments(int argc, char** argv);
// Loads the plugins of HORMODULAR_PLUGINS, then `plugins`; prints the error and returns false.
bool loadPlugins(const std::vector<std::string>& plugins);

// The app of either program, with --version and the option rules (applyOptionRules).
void prepareApp(CLI::App& app);
// Parses and runs the subcommand; returns the exit code (errors printed as "error: …").
int runCommandLine(CLI::App& app, int argc, char** argv);

}  // namespace hormodular::cli
