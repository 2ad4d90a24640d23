// SPDX-License-Identifier: GPL-3.0-or-later
// `discover`: the hormone protocol alone, without physics — shared by the CLI and the Python module.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "app/module_emulation.hpp"
#include "app/run_request.hpp"
#include "hormodular/gait/module_rule.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormones/threaded_run.hpp"

namespace hormodular::app {

struct Discovery {
  LoadedRobot loaded;
  Protocol protocol = Protocol::tree();
  std::shared_ptr<GaitLibrary> gaits;  // when --gaits was given
  GaitModelPtr gaitModel;              // when --gait-model was given
  ProtocolOutcome outcome;
  std::optional<std::string> configuration;  // its text, when found
  bool hasGait = false;
  std::optional<double> frequency;          // Hz, of the configuration's gait
  TransportSettings transport;              // with the seed
  std::optional<ThreadedOutcome> threaded;  // with --threads
  // --emulate-modules: what each emulated module's firmware found, when every module had its key
  // (or at the step limit), and the firmware's size.
  struct Emulated {
    std::vector<EmulatedModuleStatus> modules;
    std::vector<int> differing;  // modules whose key or signature is not the C++ protocol's
    double seconds = 0;          // MCU time run
    std::size_t flashBytes = 0, ramBytes = 0;
  };
  std::optional<Emulated> emulated;
  // Each module's parameters are shown: a gait folder was given, or a module rule (rule:FILE).
  bool showsParameters() const { return gaits || (gaitModel && ruleOf(*gaitModel)); }
};

// Loads the robot (and the gait folder) and runs the protocol; notes go to `notes`.
Discovery runDiscovery(const DiscoverRequest& request, Diagnostics* notes);
// What `discover --json` prints.
nlohmann::ordered_json discoveryJson(const Discovery& discovery);

}  // namespace hormodular::app
