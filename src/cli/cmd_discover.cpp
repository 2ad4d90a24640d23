// SPDX-License-Identifier: GPL-3.0-or-later
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/number_option.hpp"
#include "cli/run_setup.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/threaded_run.hpp"

namespace hormodular::cli {

namespace {

struct DiscoverArgs {
  std::string robot;
  std::string protocol;
  std::string gaits;
  bool json = false;
  TransportSettings transport;
  std::uint64_t seed = 1;
  bool threads = false;
};

void discover(const DiscoverArgs& args) {
  const LoadedRobot loaded = loadRobotFile(args.robot);
  printDiagnostics(loaded.notes);
  const RobotDescription& robot = *loaded.robot;
  const Protocol protocol =
      chooseProtocol(args.protocol, args.gaits.empty() ? std::nullopt : std::optional<std::filesystem::path>(args.gaits));
  std::shared_ptr<GaitLibrary> gaits;
  if (!args.gaits.empty()) {
    Diagnostics notes;
    gaits = std::make_shared<GaitLibrary>(readGaitLibrary(args.gaits, frequencyTablesFor(args.gaits, robot), &notes));
    printDiagnostics(notes);
    if (gaits->protocol != protocol)
      throw Error({args.gaits, 0}, "the gait folder is keyed for the " + protocolName(gaits->protocol) +
                                       " protocol, not the " + protocolName(protocol) + " protocol");
  }
  TransportSettings transport = args.transport;
  transport.seed = args.seed;
  if (transport.concurrent() && protocol != Protocol::Tree)
    throw Error("the concurrent transport (--loss, --duplicate, --latency-ms, --drift-ppm, --random-phase) needs the tree protocol");
  if (transport.concurrent() && args.threads)
    throw Error("--threads runs the lock-step protocol on threads: it does not combine with the concurrent transport");
  std::optional<ThreadedOutcome> threaded;
  if (args.threads) threaded = runProtocolThreaded(loaded.robot, ModuleProgramSetup{protocol, gaits});
  const ProtocolOutcome outcome =
      threaded ? threaded->protocol : runProtocolDry(loaded.robot, ModuleProgramSetup{protocol, gaits}, transport);
  const auto configuration =
      outcome.configuration ? std::optional(configurationText(protocol, *outcome.configuration)) : std::nullopt;
  const bool hasGait = gaits && outcome.configuration && gaits->tables.count(*outcome.configuration);
  std::optional<double> frequency;
  if (hasGait) frequency = gaits->frequencies.find(*outcome.configuration);
  const double f = frequency.value_or(0);

  if (args.json) {
    nlohmann::ordered_json j;
    j["robot"] = robot.name();
    j["protocol"] = protocolName(protocol);
    j["configuration"] = configuration ? nlohmann::json(*configuration) : nlohmann::json();
    if (hasGait && protocol == Protocol::Tree) j["configuration_name"] = gaits->robotNames.at(*outcome.configuration);
    j["discovery_steps"] = outcome.discoverySteps ? nlohmann::json(*outcome.discoverySteps) : nlohmann::json();
    if (!threaded) j["max_payload_bytes"] = outcome.maxPayloadBytes;
    if (transport.concurrent())
      j["transport"] = {{"loss", transport.loss},         {"duplicate", transport.duplicate},
                        {"latency_ms", transport.latencyMs}, {"drift_ppm", transport.driftPpm},
                        {"random_phase", transport.randomPhase}, {"seed", transport.seed}};
    if (transport.concurrent()) {
      j["first_complete_step"] = outcome.firstCompleteStep ? nlohmann::json(*outcome.firstCompleteStep) : nlohmann::json();
      j["settled_step"] = outcome.discoveryCompleteStep ? nlohmann::json(*outcome.discoveryCompleteStep) : nlohmann::json();
    }
    if (threaded) j["threads"] = {{"threads", threaded->threads}, {"dropped_full_queue", threaded->dropped}};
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
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << robot.name() << ": " << protocolName(protocol) << " protocol, configuration "
            << configuration.value_or("not recognised");
  if (hasGait && protocol == Protocol::Tree) std::cout << " (" << gaits->robotNames.at(*outcome.configuration) << ")";
  std::cout << "\n\n";
  const int keyWidth = protocol == Protocol::Tree ? 17 : 8;
  std::cout << std::left << std::setw(8) << "module" << std::setw(10) << "local ID" << std::setw(10) << "role"
            << std::setw(keyWidth) << "key" << std::setw(8) << "step" << (gaits ? "A O Phi f" : "") << "\n";
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    const ModuleStatus& m = outcome.modules[i];
    std::cout << std::left << std::setw(8) << i << std::setw(10) << (m.localId ? std::to_string(m.localId->value()) : "-")
              << std::setw(10) << roleName(m.role) << std::setw(keyWidth) << (m.key ? std::to_string(*m.key) : "-")
              << std::setw(8) << formatOptional(outcome.keySteps[i]);
    if (gaits && m.parameters && frequency)
      std::cout << formatNumber(m.parameters->amplitude) << ' ' << formatNumber(m.parameters->offset) << ' '
                << formatNumber(m.parameters->phase) << ' ' << formatNumber(f);
    else if (gaits)
      std::cout << "-";
    std::cout << "\n";
  }
  std::cout << "\n";
  if (outcome.discoverySteps)
    std::cout << "  discovery    " << *outcome.discoverySteps << " communication steps after the local IDs\n";
  if (!threaded) std::cout << "  payload      at most " << outcome.maxPayloadBytes << " bytes per hormone\n";
  if (transport.concurrent()) {
    std::cout << "  transport    " << transportText(transport) << "\n";
    if (outcome.firstCompleteStep && outcome.discoveryCompleteStep)
      std::cout << "  keys         every module holds its final key from step " << *outcome.firstCompleteStep
                << "; none changes after step " << *outcome.discoveryCompleteStep << " (of "
                << kConcurrentDryPeriodsPerModule * (robot.moduleCount() + 5) << ")\n";
  }
  if (threaded)
    std::cout << "  threads      " << threaded->threads << " module threads, bounded queues of " << kPortQueueCapacity
              << " hormones per port, " << threaded->dropped << " dropped\n";
  if (!outcome.discoverySteps && transport.concurrent())
    std::cout << "  discovery did not complete within " << kConcurrentDryPeriodsPerModule * (robot.moduleCount() + 5)
              << " communication periods\n";
  if (gaits && outcome.configuration && !hasGait)
    std::cout << "  no gait table for this configuration in " << args.gaits << ": evolve one with `hormodular evolve "
              << args.robot << " --protocol " << protocolName(protocol) << " --out DIR`\n";
  if (!outcome.configuration && protocol == Protocol::Thesis)
    std::cout << "  the thesis protocol knows 2, 3 and 4 limbs (MultiDof-11-2, tripod, quad): try --protocol tree\n";
}

}  // namespace

void registerDiscoverCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("discover", "Run only the hormone protocol (no physics): what every module finds out");
  sub->footer(
      "Prints, per module index, its local ID, role, gait-table key and the communication step it got the key;\n"
      "with --gaits also its parameters. Then the configuration (thesis: its name; tree: the signature),\n"
      "discovery steps and the largest hormone payload. Default protocol: the gait folder's, else tree.");
  auto args = std::make_shared<DiscoverArgs>();
  sub->add_option("robot", args->robot, "Robot file (XML)")->required();
  sub->add_option("--protocol", args->protocol, "thesis or tree (default: the gait folder's; tree without one)");
  sub->add_option("--gaits", args->gaits, "Gait folder: show each module's parameters")->check(CLI::ExistingDirectory);
  addTransportOptions(sub, args->transport);
  addNumberOption(sub, "--seed", args->seed, NumberRule::wholeBetween(0, 4294967295.0),
                  "Seed of the concurrent transport's clocks, losses and delays (default 1)");
  sub->add_flag("--threads", args->threads,
                "Run every module program on its own thread, exchanging hormones through bounded queues");
  sub->add_flag("--json", args->json, "Print one JSON object");
  sub->callback([args] { discover(*args); });
}

}  // namespace hormodular::cli
