// SPDX-License-Identifier: GPL-3.0-or-later
// How the CLI's flags fill the application layer's requests (src/app): the run options of
// simulate, render, view and drive, the physics settings, the transport.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "app/run_request.hpp"
#include "app/run_setup.hpp"
#include "app/stopwatch.hpp"
#include "cli/number_option.hpp"

namespace hormodular::cli {

using namespace hormodular::app;  // the CLI is a face of the application layer (src/app)

// The physics settings from --physics, --module, --settings, --dt, …
// `manyTerrains`: --terrain may be given several times (evolve's terrain set).
void addSettingsOptions(CLI::App* app, SettingsRequest& settings, bool manyTerrains = false);
struct SimulationCli : SettingsRequest {
  void addTo(CLI::App* app) { addSettingsOptions(app, *this); }
};

// A run request filled from the flags.
struct RunCli : RunRequest {
  void addTo(CLI::App* app, double defaultTime = 30.0, bool robotRequired = true);
  // What only `simulate` takes: --scenario, the concurrent transport, --threads.
  void addSimulateOptionsTo(CLI::App* app);
};

// --loss, --duplicate, --latency-ms, --drift-ppm, --random-phase (simulate and discover).
// The registered gait models for --help: "sinusoid (the thesis' …), cpg (…; K in [0, 20])".
std::string gaitModelsHelp();
// The registered fitness measures for --help: "speed (the straight-line …; cm/s)".
std::string fitnessHelp();
void addProgramOption(CLI::App* app, bool& firmware);  // --program cpp|firmware
void addTransportOptions(CLI::App* app, TransportSettings& transport);

// A numeric option of the option table (app/run_request.hpp), with its rule and help.
template <class T>
CLI::Option* addNumberOption(CLI::App* app, const NumberOption& option, T& target, const std::string& more = "") {
  return addNumberOption(app, option.flag(), target, option.rule, option.help + more);
}

// prepareRun printing the notes (the CLI's form).
PreparedRun prepareRun(const RunCli& args);

}  // namespace hormodular::cli
