// SPDX-License-Identifier: GPL-3.0-or-later
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/discovery.hpp"
#include "cli/commands.hpp"
#include "cli/number_option.hpp"
#include "cli/run_options.hpp"
#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/numbers.hpp"
#include "hormones/threaded_run.hpp"

namespace hormodular::cli {

namespace {

std::string oneDecimal(double value) {
  std::ostringstream text;
  text << std::fixed << std::setprecision(1) << value;
  return text.str();
}

struct DiscoverArgs : DiscoverRequest {
  bool json = false;
};

void discover(const DiscoverArgs& args) {
  const Discovery d = printingNotes([&](Diagnostics* notes) { return runDiscovery(args, notes); });
  if (args.json) {
    std::cout << discoveryJson(d).dump(2) << "\n";
    return;
  }
  const RobotDescription& robot = *d.loaded.robot;
  const Protocol protocol = d.protocol;
  const auto& gaits = d.gaits;
  const ProtocolOutcome& outcome = d.outcome;
  const auto& configuration = d.configuration;
  const bool hasGait = d.hasGait;
  const auto& frequency = d.frequency;
  const auto& threaded = d.threaded;
  const TransportSettings& transport = d.transport;
  const double f = frequency.value_or(0);
  std::cout << robot.name() << ": " << protocolName(protocol) << " protocol, configuration "
            << configuration.value_or("not recognised");
  if (hasGait && protocol.usesIndex()) std::cout << " (" << gaits->robotNames.at(*outcome.configuration) << ")";
  std::cout << "\n\n";
  const int keyWidth = protocol.usesIndex() ? 17 : 8;
  std::cout << std::left << std::setw(8) << "module" << std::setw(10) << "local ID" << std::setw(10) << "role"
            << std::setw(keyWidth) << "key" << std::setw(8) << "step" << (d.showsParameters() ? "A O Phi f" : "")
            << "\n";
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    const ModuleStatus& m = outcome.modules[i];
    std::cout << std::left << std::setw(8) << i << std::setw(10)
              << (m.localId ? std::to_string(m.localId->value()) : "-") << std::setw(10) << roleName(m.role)
              << std::setw(keyWidth) << (m.key ? std::to_string(*m.key) : "-") << std::setw(8)
              << formatOptional(outcome.keySteps[i]);
    if (d.showsParameters() && m.parameters && frequency)
      std::cout << formatNumber(m.parameters->amplitude) << ' ' << formatNumber(m.parameters->offset) << ' '
                << formatNumber(m.parameters->phase) << ' ' << formatNumber(f);
    else if (d.showsParameters())
      std::cout << "-";
    std::cout << "\n";
  }
  std::cout << "\n";
  if (outcome.discoverySteps)
    std::cout << "  discovery    " << *outcome.discoverySteps << " communication steps after the local IDs\n";
  if (!threaded) std::cout << "  payload      at most " << outcome.maxPayloadBytes << " bytes per hormone\n";
  if (const auto& e = d.emulated) {
    std::cout << "  emulated     " << e->modules.size() << " ATmega2560s running the module firmware (" << e->flashBytes
              << " bytes of flash, " << e->ramBytes << " of RAM) over their UARTs for " << oneDecimal(e->seconds)
              << " s of their time: ";
    if (e->differing.empty())
      std::cout << "every module found the key and signature above\n";
    else
      std::cout << modulesText(e->differing) << " found another key or signature than above\n";
  }
  const long periods = concurrentDryRunPeriods(robot);
  if (transport.concurrent()) {
    std::cout << "  transport    " << transportText(transport) << "\n";
    if (outcome.settled && outcome.firstCompleteStep && outcome.discoveryCompleteStep)
      std::cout << "  keys         every module holds its final key from step " << *outcome.firstCompleteStep
                << "; none changes after step " << *outcome.discoveryCompleteStep << " (of " << periods
                << "), and they are the lossless run's\n";
  }
  if (threaded)
    std::cout << "  threads      " << threaded->threads << " module threads, bounded queues of " << kPortQueueCapacity
              << " hormones per port, " << threaded->dropped << " dropped\n";
  if (transport.concurrent() && !outcome.settled) {
    std::cout << "  not settled  discovery did not end agreed and stable within " << periods
              << " communication periods: ";
    if (!outcome.disagreeing.empty())
      std::cout << modulesText(outcome.disagreeing) << " hold a key or configuration the lossless run does not give";
    else
      std::cout << "the modules' keys were still changing in the last quarter of the run";
    std::cout << "; these are not the robot's keys\n";
  }
  if (const ModuleRule* rule = d.gaitModel ? ruleOf(*d.gaitModel) : nullptr)
    std::cout << "  rule         every module's parameters from " << d.gaitModel->name() << " (" << rule->hidden()
              << (rule->hidden() == 1 ? " hidden unit)\n" : " hidden units)\n");
  else if (gaits && outcome.configuration && !hasGait)
    std::cout << "  no gait table for this configuration in " << args.gaits << ": evolve one with `hormodular evolve "
              << args.robot << " --protocol " << protocolName(protocol) << " --out DIR`\n";
  if (outcome.heads.size() > 1) std::cout << "  the modules do not agree: " << severalHeadsText(outcome) << "\n";
  if (!outcome.settled && !transport.concurrent())
    std::cout << "  the modules' keys did not settle within " << dryRunStepLimit(robot) << " communication steps\n";
  if (!outcome.configuration && protocol == Protocol::thesis())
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
  addProgramOption(sub, args->firmware);
  sub->add_flag("--emulate-modules", args->emulateModules,
                "Also run the module firmware on one emulated ATmega2560 per module (simavr), wired as the robot "
                "is bolted, and compare what each finds with the protocol above (tree protocol; avr-gcc)");
  sub->add_option("--gaits", args->gaits, "Gait folder: show each module's parameters")->check(existingFolder());
  sub->add_option("--gait-model", args->gaitModel,
                  "Gait model (default: what the gait folder records): " + gaitModelsHelp() + "; or " + kRuleSpecHelp +
                      " (shows each module's parameters, no gait folder needed)");
  addTransportOptions(sub, args->transport);
  addNumberOption(sub, "--seed", args->seed, options::seed().rule,
                  "Seed of the concurrent transport's clocks, losses and delays (default 1)");
  sub->add_flag("--threads", args->threads,
                "Run every module program on its own thread, exchanging hormones through bounded queues");
  sub->add_flag("--json", args->json, "Print one JSON object");
  sub->callback([args] { discover(*args); });
}

}  // namespace hormodular::cli
