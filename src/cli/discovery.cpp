// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli/discovery.hpp"

#include "cli/run_setup.hpp"

namespace hormodular::cli {

Discovery runDiscovery(const DiscoverArgs& args, Diagnostics* notes) {
  Discovery d;
  d.loaded = loadRobotFile(args.robot);
  if (notes) notes->insert(notes->end(), d.loaded.notes.begin(), d.loaded.notes.end());
  const RobotDescription& robot = *d.loaded.robot;
  d.protocol =
      chooseProtocol(args.protocol, args.gaits.empty() ? std::nullopt : std::optional<std::filesystem::path>(args.gaits));
  if (!args.gaits.empty()) {
    d.gaits = std::make_shared<GaitLibrary>(readGaitLibrary(args.gaits, frequencyTablesFor(args.gaits, robot), notes));
    if (d.gaits->protocol != d.protocol)
      throw Error({args.gaits, 0}, "the gait folder is keyed for the " + protocolName(d.gaits->protocol) +
                                       " protocol, not the " + protocolName(d.protocol) + " protocol");
  }
  d.outcome = runProtocolDry(d.loaded.robot, ModuleProgramSetup{d.protocol, d.gaits});
  if (d.outcome.configuration) d.configuration = configurationText(d.protocol, *d.outcome.configuration);
  d.hasGait = d.gaits && d.outcome.configuration && d.gaits->tables.count(*d.outcome.configuration);
  if (d.hasGait) d.frequency = d.gaits->frequencies.find(*d.outcome.configuration);
  return d;
}

nlohmann::ordered_json discoveryJson(const Discovery& d) {
  const RobotDescription& robot = *d.loaded.robot;
  const Protocol protocol = d.protocol;
  const auto& gaits = d.gaits;
  const ProtocolOutcome& outcome = d.outcome;
  const auto& configuration = d.configuration;
  const bool hasGait = d.hasGait;
  const auto& frequency = d.frequency;
  const double f = frequency.value_or(0);
  nlohmann::ordered_json j;
  j["robot"] = robot.name();
  j["protocol"] = protocolName(protocol);
  j["configuration"] = configuration ? nlohmann::json(*configuration) : nlohmann::json();
  if (hasGait && protocol == Protocol::Tree) j["configuration_name"] = gaits->robotNames.at(*outcome.configuration);
  j["discovery_steps"] = outcome.discoverySteps ? nlohmann::json(*outcome.discoverySteps) : nlohmann::json();
  j["max_payload_bytes"] = outcome.maxPayloadBytes;
  nlohmann::ordered_json modules = nlohmann::ordered_json::array();
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    const ModuleStatus& m = outcome.modules[i];
    nlohmann::ordered_json module;
    module["index"] = i;
    module["local_id"] = m.localId ? nlohmann::json(m.localId->value()) : nlohmann::json();
    module["role"] = roleName(m.role);
    module["key"] = m.key ? nlohmann::json(*m.key) : nlohmann::json();
    module["discovered_step"] = outcome.keySteps[i] ? nlohmann::json(*outcome.keySteps[i]) : nlohmann::json();
    if (gaits)
      module["parameters"] = m.parameters && frequency
                                 ? nlohmann::json({m.parameters->amplitude, m.parameters->offset, m.parameters->phase, f})
                                 : nlohmann::json();
    modules.push_back(module);
  }
  j["modules"] = modules;
  return j;
}

}  // namespace hormodular::cli
