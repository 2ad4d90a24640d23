// SPDX-License-Identifier: GPL-3.0-or-later
#include "app/discovery.hpp"

#include <algorithm>

#include "app/robot_json.hpp"
#include "app/run_setup.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"

namespace hormodular::app {

namespace {

// The module firmware on one emulated MCU per module, run until every module has held its key for
// five communication steps (or the dry run's step limit).
Discovery::Emulated discoverEmulated(const DiscoverRequest& args, const Discovery& d) {
  const auto named = [&args](const std::string& option) { return spelled(option, args.style); };
  const std::string flag = named("--emulate-modules");
  requireModuleEmulation(flag);
  checkFirmwareProtocol(flag, d.protocol, args.style);
  if (args.program || args.firmware || args.threads)
    throw Error(flag + " runs the module firmware on emulated MCUs; it does not take " + named("--program") + " or " +
                named("--threads"));
  const TransportSettings& t = args.transport;
  if (t.loss != 0 || t.duplicate != 0 || t.latencyMs != 0 || t.randomPhase)
    throw Error(flag + ": the links are the modules' own UART wires, so " + named("--loss") + ", " +
                named("--duplicate") + ", " + named("--latency-ms") + " and " + named("--random-phase") +
                " do not apply (" + named("--drift-ppm") + " sets each module's resonator error)");
  GaitLibrary empty;
  empty.protocol = Protocol::tree();
  const GaitLibrary& library = d.gaits ? *d.gaits : empty;
  const TemporaryFolder folder("hormodular-discover");
  const auto build =
      buildModuleFirmware(library, *chooseGaitModel("", library), args.gaits.empty() ? "(no gait folder)" : args.gaits,
                          folder.path() / "module.hex", folder.path() / "module.elf");
  const RobotDescription& robot = *d.loaded.robot;
  EmulatedModules emulator(emulatedModulesSetup(robot, build.elf, t.driftPpm, args.seed, true));
  constexpr double kStep = EmulatedModules::kCommunicationPeriod;
  Discovery::Emulated result;
  result.flashBytes = build.flashBytes;
  result.ramBytes = build.ramBytes;
  int stable = 0;
  for (long step = 1; step <= dryRunStepLimit(robot) && stable < 5; ++step) {
    emulator.advanceTo(static_cast<double>(step + 1) * kStep);
    std::vector<EmulatedModuleStatus> now;
    for (int i = 0; i < emulator.modules(); ++i) now.push_back(emulator.status(i));
    const bool keyed = std::all_of(now.begin(), now.end(), [](const auto& s) { return s.key.has_value(); });
    const bool same = keyed && !result.modules.empty() &&
                      std::equal(now.begin(), now.end(), result.modules.begin(), [](const auto& a, const auto& b) {
                        return a.key == b.key && a.signature == b.signature;
                      });
    stable = same ? stable + 1 : 0;
    result.modules = std::move(now);
  }
  result.seconds = emulator.time();
  for (size_t i = 0; i < result.modules.size(); ++i)
    if (result.modules[i].key != d.outcome.modules.at(i).key ||
        result.modules[i].signature != d.outcome.modules.at(i).configuration)
      result.differing.push_back(static_cast<int>(i));
  return result;
}

}  // namespace

Discovery runDiscovery(const DiscoverRequest& args, Diagnostics* notes) {
  Discovery d;
  options::seed().check(static_cast<double>(args.seed), args.style);
  options::loss().check(args.transport.loss, args.style);
  options::duplicate().check(args.transport.duplicate, args.style);
  options::latencyMs().check(args.transport.latencyMs, args.style);
  options::driftPpm().check(args.transport.driftPpm, args.style);
  d.loaded = loadRequestedRobot(args.robot, args.robotGiven);
  if (notes) notes->insert(notes->end(), d.loaded.notes.begin(), d.loaded.notes.end());
  const RobotDescription& robot = *d.loaded.robot;
  d.protocol = chooseProtocol(
      args.protocol, args.gaits.empty() ? std::nullopt : std::optional<std::filesystem::path>(args.gaits), args.style);
  // simulate takes the robot file's gait folder (and its protocol); discover only --gaits: say so
  // where the two would run different protocols.
  if (const auto& folder = robot.gaitTableFolder(); notes && !args.program && args.gaits.empty() &&
                                                    args.protocol.empty() && !isRuleSpec(args.gaitModel) && folder &&
                                                    std::filesystem::is_directory(*folder))
    if (const Protocol simulated = gaitFolderProtocol(*folder); simulated != d.protocol) {
      Diagnostic note;
      note.where = SourceLocation{robot.sourceFile(), 0};
      note.message = "its <gaitTableFolder> " + folder->string() + " is keyed for the " + protocolName(simulated) +
                     " protocol, which simulate runs; discover runs the " + protocolName(d.protocol) +
                     " protocol unless given " + spelledWith("--protocol", protocolName(simulated), args.style) +
                     " or " + spelled("--gaits", args.style);
      notes->push_back(std::move(note));
    }
  if (!args.gaits.empty()) {
    d.gaits = std::make_shared<GaitLibrary>(readGaitLibrary(args.gaits, frequencyTablesFor(args.gaits, robot), notes));
    if (d.gaits->protocol != d.protocol)
      throw Error({args.gaits, 0}, "the gait folder is keyed for the " + protocolName(d.gaits->protocol) +
                                       " protocol, not the " + protocolName(d.protocol) + " protocol");
  }
  d.transport = args.transport;
  d.transport.seed = args.seed;
  if (d.transport.concurrent() && !d.protocol.definition().supportsConcurrent())
    throw Error("the concurrent transport (" + spelled("--loss", args.style) + ", " +
                spelled("--duplicate", args.style) + ", " + spelled("--latency-ms", args.style) + ", " +
                spelled("--drift-ppm", args.style) + ", " + spelled("--random-phase", args.style) +
                ") needs the tree protocol");
  if (d.transport.concurrent() && args.threads)
    throw Error(spelled("--threads", args.style) +
                " runs the lock-step protocol on threads: it does not combine with the concurrent transport");
  ModuleProgramSetup setup{d.protocol, d.gaits};
  if (!args.gaitModel.empty()) {
    // A module rule needs no gait folder: every module works out its parameters from its place.
    auto gaits = d.gaits ? d.gaits : std::make_shared<GaitLibrary>();
    if (!d.gaits) gaits->protocol = d.protocol;
    d.gaitModel = chooseGaitModel(args.gaitModel, *gaits, args.style);
    if (const ModuleRule* rule = ruleOf(*d.gaitModel)) {
      checkRuleProtocol(args.gaitModel, d.protocol, args.style);
      setup.gaits = gaits;
      d.frequency = rule->frequencyHz();
    }
    setup.gaitModel = d.gaitModel;
  }
  if (args.program && args.firmware)
    throw Error(spelled("--program", args.style) +
                " firmware runs the module firmware, not a module program of your own");
  setup.program = args.firmware ? firmwareProgramFor(d.protocol, nullptr, args.style) : args.program;
  if (args.threads) d.threaded = runProtocolThreaded(d.loaded.robot, setup);
  d.outcome = d.threaded ? d.threaded->protocol : runProtocolDry(d.loaded.robot, setup, d.transport);
  if (args.emulateModules) d.emulated = discoverEmulated(args, d);
  if (d.outcome.configuration) d.configuration = configurationText(d.protocol, *d.outcome.configuration);
  d.hasGait = d.gaits && d.outcome.configuration && d.gaits->tables.count(*d.outcome.configuration);
  if (d.hasGait && !(d.gaitModel && ruleOf(*d.gaitModel)))
    d.frequency = d.gaits->frequencies.find(*d.outcome.configuration);
  return d;
}

nlohmann::ordered_json discoveryJson(const Discovery& d) {
  const ProtocolOutcome& outcome = d.outcome;
  const TransportSettings& transport = d.transport;
  nlohmann::ordered_json j;
  j["robot"] = d.loaded.robot->name();
  j["protocol"] = protocolName(d.protocol);
  if (d.gaitModel) j["gait_model"] = d.gaitModel->name();
  j["configuration"] = d.configuration ? nlohmann::json(*d.configuration) : nlohmann::json();
  if (d.hasGait && d.protocol.usesIndex()) j["configuration_name"] = d.gaits->robotNames.at(*outcome.configuration);
  j["discovery_steps"] = outcome.discoverySteps ? nlohmann::json(*outcome.discoverySteps) : nlohmann::json();
  if (!d.threaded) j["max_payload_bytes"] = outcome.maxPayloadBytes;
  if (outcome.heads.size() > 1) j["heads"] = outcome.heads;  // the modules do not agree on one robot
  if (!outcome.settled) j["settled"] = false;
  if (!outcome.disagreeing.empty()) j["disagreeing"] = outcome.disagreeing;  // keys the lossless run does not give
  if (transport.concurrent()) {
    j["transport"] = {
        {"loss", transport.loss},          {"duplicate", transport.duplicate},      {"latency_ms", transport.latencyMs},
        {"drift_ppm", transport.driftPpm}, {"random_phase", transport.randomPhase}, {"seed", transport.seed}};
    j["first_complete_step"] =
        outcome.firstCompleteStep ? nlohmann::json(*outcome.firstCompleteStep) : nlohmann::json();
    j["settled_step"] =
        outcome.discoveryCompleteStep ? nlohmann::json(*outcome.discoveryCompleteStep) : nlohmann::json();
  }
  if (d.threaded) j["threads"] = {{"threads", d.threaded->threads}, {"dropped_full_queue", d.threaded->dropped}};
  nlohmann::ordered_json modules = nlohmann::ordered_json::array();
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    const ModuleStatus& m = outcome.modules[i];
    nlohmann::ordered_json module;
    module["index"] = i;
    module["local_id"] = m.localId ? nlohmann::json(m.localId->value()) : nlohmann::json();
    module["role"] = roleName(m.role);
    module["key"] = m.key ? nlohmann::json(*m.key) : nlohmann::json();
    module["discovered_step"] = outcome.keySteps[i] ? nlohmann::json(*outcome.keySteps[i]) : nlohmann::json();
    if (m.rulePlace) module["rule_place"] = rulePlaceJson(*m.rulePlace);
    if (d.showsParameters())
      module["parameters"] =
          m.parameters && d.frequency
              ? nlohmann::json({m.parameters->amplitude, m.parameters->offset, m.parameters->phase, *d.frequency})
              : nlohmann::json();
    modules.push_back(module);
  }
  j["modules"] = modules;
  if (d.emulated) {
    nlohmann::ordered_json emulated;
    emulated["mcu"] = "ATmega2560";
    emulated["flash_bytes"] = d.emulated->flashBytes;
    emulated["ram_bytes"] = d.emulated->ramBytes;
    emulated["mcu_seconds"] = d.emulated->seconds;
    emulated["keys_as_cpp"] = d.emulated->differing.empty();
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (size_t i = 0; i < d.emulated->modules.size(); ++i) {
      const auto& s = d.emulated->modules[i];
      list.push_back({{"index", i},
                      {"local_id", s.localId ? nlohmann::json(*s.localId) : nlohmann::json()},
                      {"key", s.key ? nlohmann::json(*s.key) : nlohmann::json()},
                      {"discovered_step", s.discoveredStep ? nlohmann::json(*s.discoveredStep) : nlohmann::json()},
                      {"frames_dropped", s.framesDropped + s.framesOverflow}});
    }
    emulated["modules"] = list;
    j["emulated"] = emulated;
  }
  return j;
}

}  // namespace hormodular::app
