// SPDX-License-Identifier: GPL-3.0-or-later
// `discover`: the hormone protocol alone, without physics — shared by the CLI and the Python module.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "app/run_request.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormones/threaded_run.hpp"

namespace hormodular::app {

struct Discovery {
  LoadedRobot loaded;
  Protocol protocol = Protocol::tree();
  std::shared_ptr<GaitLibrary> gaits;  // when --gaits was given
  ProtocolOutcome outcome;
  std::optional<std::string> configuration;  // its text, when found
  bool hasGait = false;
  std::optional<double> frequency;          // Hz, of the configuration's gait
  TransportSettings transport;              // with the seed
  std::optional<ThreadedOutcome> threaded;  // with --threads
};

// Loads the robot (and the gait folder) and runs the protocol; notes go to `notes`.
Discovery runDiscovery(const DiscoverRequest& request, Diagnostics* notes);
// What `discover --json` prints.
nlohmann::ordered_json discoveryJson(const Discovery& discovery);

}  // namespace hormodular::app
