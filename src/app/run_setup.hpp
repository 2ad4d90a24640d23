// SPDX-License-Identifier: GPL-3.0-or-later
// What `simulate`, `render`, `view` and the Python module share: the robot, the controller
// (hormones, open-loop, or the caller's own), the physics settings and the run timing, from a request.
#pragma once

#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "app/module_emulation.hpp"
#include "app/run_request.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/topology/robot_description.hpp"
#include "hormodular/viz/render.hpp"

namespace hormodular::app {

// The transport as one line for reports ("loss 10 %, latency 20 ms, …"); "ideal" when none.
std::string transportText(const TransportSettings& transport);

struct PreparedRun {
  LoadedRobot loaded;
  SimulationSettings settings;
  std::unique_ptr<RobotController> controller;
  HormoneController* hormones = nullptr;  // when the controller is the hormone controller
  std::optional<ProtocolOutcome> outcome;
  std::shared_ptr<const GaitLibrary> gaits;  // the hormone controller's gait tables
  std::string gaitSource;                    // where they came from
  RunOptions options;
  GaitModelPtr gaitModel;           // the hormone controller's
  std::optional<Fitness> fitness;   // the run's score is reported in it (--fitness)
  std::vector<Waypoint> waypoints;  // the route the report follows (--waypoints)
  double waypointRadius = kDefaultWaypointRadius;
  bool defaultGait = true;                        // a configuration without a table runs the default gait
  double gaitFrequency = 0;                       // Hz; 0 when no gait will run
  std::string description;                        // "hormone controller" / "open-loop gait from FILE"
  bool ownController = false;                     // the request's own controller drives the joints
  std::string moduleProgram = "cpp";              // what the modules run: cpp, firmware, or own
  OptionStyle style = OptionStyle::Cli;           // how messages name the options
  EmulatedModulesController* emulated = nullptr;  // --emulate-modules: the controller
  ScenarioTarget* scenarioTarget = nullptr;       // what a scenario's events happen to: either of the two
  std::vector<std::filesystem::path> inputs;      // every file read: no output may replace one
  std::optional<Scenario> scenario;               // --scenario
  // A fresh controller with the same inputs (for restarting a viewer).
  std::function<std::unique_ptr<RobotController>()> makeController;
  // False when the protocol found a configuration the gait folder has no table for (tree).
  bool configurationHasGait() const;
  // What the head saw when the protocol did not recognise the robot, or which configuration has no
  // gait; empty otherwise.
  std::string unrecognisedMessage() const;
  // Per-module colours by discovered role (grey until a module has its parameters); empty for open-loop.
  std::vector<std::array<float, 4>> moduleColours() const;
};

// Colours by discovered role (grey while a module has no parameters, or has failed), by module index.
std::vector<std::array<float, 4>> roleColours(const HormoneController& controller);

// Where the frequencies of `--gaits DIR` come from: DIR/frequencies.txt, else the robot file's
// <frequencyTable> (docs/spec.md §4).
std::vector<std::filesystem::path> frequencyTablesFor(const std::filesystem::path& gaits,
                                                      const RobotDescription& robot);
// A step number for tables, "-" when there is none.
std::string formatOptional(const std::optional<long>& v);

// What `--gait-model` says (checked against what the gait folders hold), else the folders' model.
// Appends the regular files in `folder` (a run's inputs: no output may replace one).
void addFolderFiles(const std::filesystem::path& folder, std::vector<std::filesystem::path>* files);

// --program firmware: the module firmware's program factory, after checking that it runs this
// protocol and gait model (nullptr for a null model: discovery only). Throws Error naming --program.
ModuleProgramFactory firmwareProgramFor(const Protocol& protocol, const GaitModel* model, OptionStyle style);
// Throws Error(`named`: …) unless `protocol` is the tree protocol, the one the module firmware
// speaks, pointing at the shipped tree-protocol gait folder.
void checkFirmwareProtocol(const std::string& named, const Protocol& protocol, OptionStyle style);

// Whether a --gait-model names a module rule ("rule:FILE", or "rule:" naming none).
inline bool isRuleSpec(const std::string& gaitModel) {
  return gaitModel.rfind("rule:", 0) == 0;
}
// A module rule (--gait-model rule:FILE) runs on the places the tree protocol gives: an Error for another protocol.
void checkRuleProtocol(const std::string& gaitModel, const Protocol& protocol, OptionStyle style);
GaitModelPtr chooseGaitModel(const std::string& option, const GaitLibrary& gaits, OptionStyle style = OptionStyle::Cli);

// What `--protocol` says, else the protocol `gaitFolder` was made for (the tree protocol without one).
Protocol chooseProtocol(const std::string& option, const std::optional<std::filesystem::path>& gaitFolder,
                        OptionStyle style = OptionStyle::Cli);

// The offscreen OpenGL the environment asks for: HORMODULAR_GL=egl|osmesa, else any (the library
// itself never reads the environment).
GlBackend glBackendFromEnvironment();

// Throws Error when `output` is one of the run's input files.
void refuseOutputOverInput(const PreparedRun& run, const std::string& output);

// Loads everything and checks it (gait tables cover the protocol's keys, genotype rows…). The
// notes (warnings about the files) go to `notes`, also those before an error.
PreparedRun prepareRun(const RunRequest& request, Diagnostics* notes);

// index, local ID, role, configuration, key, the communication step it got its parameters.
void printModuleTable(const HormoneController& controller, std::ostream& out = std::cout);

}  // namespace hormodular::app
