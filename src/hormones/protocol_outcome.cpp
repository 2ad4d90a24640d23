// SPDX-License-Identifier: GPL-3.0-or-later
// The protocol alone (dry runs, lock-step and concurrent) and the checks of what it produced:
// agreement on one robot, the keys, a gait library that covers them.
#include "hormodular/hormones/protocol_outcome.hpp"

#include <algorithm>

#include "hormodular/files.hpp"
#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol.hpp"
#include "hormones/dry_run.hpp"

namespace hormodular {

namespace {

// Concurrent: lost or late hormones can give a module a wrong local ID, and so a wrong key, for a
// while; the protocol then corrects itself. So the run goes on for the whole horizon, and a module
// counts as discovered from the step after which its key (and configuration, and parameters with
// gaits) no longer change; the local IDs likewise.
ProtocolOutcome runConcurrentDry(const RobotPtr& robot, const ModuleProgramSetup& setup,
                                 const TransportSettings& transport) {
  HormoneController controller(robot, setup, transport);
  ProtocolOutcome outcome;
  outcome.protocol = setup.protocol;
  const size_t n = controller.moduleCount();
  const long horizon = concurrentDryRunPeriods(*robot);
  struct Track {
    ModuleStatus last;
    long keyFrom = 0, idFrom = 0;  // the step the key (local ID) last changed
  };
  std::vector<Track> tracks(n);
  struct Held {
    std::optional<LocalId> localId;
    std::optional<GaitTable::Key> key;
    std::optional<std::uint64_t> configuration;
    bool parameters = false;
    bool operator==(const Held&) const = default;
  };
  std::vector<std::vector<Held>> history;  // per step, what every module held
  for (long k = 0; k <= horizon; ++k) {
    controller.advanceTo(static_cast<double>(k) * transport.commPeriod, RobotSensors{});
    history.emplace_back();
    for (size_t i = 0; i < n; ++i) {
      const ModuleStatus s = controller.status(i);
      history.back().push_back({s.localId, s.key, s.configuration, s.parameters.has_value()});
      Track& t = tracks[i];
      if (s.localId != t.last.localId) t.idFrom = k;
      if (s.key != t.last.key || s.configuration != t.last.configuration ||
          s.parameters.has_value() != t.last.parameters.has_value())
        t.keyFrom = k;
      t.last = s;
    }
  }
  for (const Track& t : tracks) outcome.modules.push_back(t.last);
  outcome.maxPayloadBytes = controller.maxPayloadBytes();
  bool complete = n > 0;
  long lastChange = 0;
  outcome.keySteps.assign(n, std::nullopt);
  for (size_t i = 0; i < n; ++i) {
    const auto& m = outcome.modules[i];
    if (m.key) outcome.keySteps[i] = tracks[i].keyFrom;
    complete = complete && m.key && m.localId && (!setup.gaits || m.parameters);
    lastChange = std::max({lastChange, tracks[i].keyFrom, tracks[i].idFrom});
  }
  nameHeads(outcome);
  // Agreed: every module ends with what the protocol gives this robot without loss, delay or
  // drift (checked against a lock-step run of the same programs); stable: nothing changed for
  // the last quarter of the run. Anything else is reported as not settled, never as found.
  const ProtocolOutcome lossless = runProtocolDry(robot, setup);
  for (size_t i = 0; i < n; ++i)
    if (outcome.modules[i].key != lossless.modules[i].key ||
        outcome.modules[i].configuration != lossless.modules[i].configuration)
      outcome.disagreeing.push_back(static_cast<int>(i));
  outcome.settled =
      complete && outcome.disagreeing.empty() && outcome.heads.size() <= 1 && horizon - lastChange >= horizon / 4;
  if (outcome.settled) {
    // The first step in which every module held the local ID it ends with, and the first from
    // there in which every module held everything it ends with.
    size_t ids = 0;
    const auto idsFinal = [&](size_t k) {
      for (size_t i = 0; i < n; ++i)
        if (history[k][i].localId != history.back()[i].localId) return false;
      return true;
    };
    while (!idsFinal(ids)) ++ids;
    size_t keys = ids;
    while (history[keys] != history.back()) ++keys;
    outcome.firstCompleteStep = static_cast<long>(keys);
    outcome.discoveryCompleteStep = lastChange;
    outcome.discoverySteps = static_cast<long>(keys - ids);
  }
  return outcome;
}

}  // namespace

ProtocolOutcome runProtocolDry(const RobotPtr& robot, const ModuleProgramSetup& setup,
                               const TransportSettings& transport) {
  if (transport.concurrent()) return runConcurrentDry(robot, setup, transport);
  HormoneController controller(robot, setup);
  ProtocolOutcome outcome;
  outcome.protocol = setup.protocol;
  DryRunWatch watch(controller.moduleCount(), setup.gaits != nullptr, dryRunQuietSteps(*robot),
                    dryRunStepLimit(*robot));
  for (long k = 0;; ++k) {
    controller.communicate(k, ControlTick{}, RobotSensors{});
    controller.deliver(k);
    if (!watch.goOn(k, controller.statuses())) break;
  }
  outcome.keySteps = watch.keySteps();
  outcome.settled = watch.settled();
  outcome.modules = controller.statuses();
  outcome.maxPayloadBytes = controller.maxPayloadBytes();
  nameHeads(outcome);
  if (setup.gaits) {
    outcome.discoveryCompleteStep = controller.discoveryCompleteStep();
  } else if (std::all_of(outcome.keySteps.begin(), outcome.keySteps.end(),
                         [](const auto& s) { return s.has_value(); })) {
    outcome.discoveryCompleteStep = **std::max_element(outcome.keySteps.begin(), outcome.keySteps.end());
  }
  if (!outcome.settled) outcome.discoveryCompleteStep.reset();
  if (outcome.discoveryCompleteStep && controller.localIdsKnownStep())
    outcome.discoverySteps = *outcome.discoveryCompleteStep - *controller.localIdsKnownStep();
  return outcome;
}

std::string configurationText(Protocol protocol, std::uint64_t configuration) {
  return protocol.definition().configurationText(configuration);
}

std::string modulesText(const std::vector<int>& modules) {
  std::string text = modules.size() == 1 ? "module " : "modules ";
  for (size_t i = 0; i < modules.size(); ++i)
    text += (i == 0 ? "" : i + 1 == modules.size() ? " and " : ", ") + std::to_string(modules[i]);
  return text;
}

std::string severalHeadsText(const ProtocolOutcome& outcome) {
  return modulesText(outcome.heads) + (outcome.heads.size() == 2 ? " both" : " all") + " act as the head";
}

void checkProtocolAgrees(const ProtocolOutcome& outcome, const RobotDescription& robot) {
  if (outcome.heads.size() > 1)
    throw Error({robot.sourceFile(), 0}, "the " + protocolName(outcome.protocol) +
                                             " protocol does not recognise this robot (" + severalHeadsText(outcome) +
                                             "; it knows the thesis' three robots): use --protocol tree");
  if (!outcome.settled)
    throw Error({robot.sourceFile(), 0}, "the " + protocolName(outcome.protocol) +
                                             " protocol does not settle on this robot (its modules keep changing "
                                             "their keys)" +
                                             (outcome.protocol.definition().unrecognisedAdvice().empty()
                                                  ? ""
                                                  : ": " + outcome.protocol.definition().unrecognisedAdvice()));
}

std::vector<GaitTable::Key> protocolKeys(const ProtocolOutcome& outcome, const RobotDescription& robot) {
  checkProtocolAgrees(outcome, robot);
  if (!outcome.configuration)
    throw Error({robot.sourceFile(), 0},
                outcome.protocol == Protocol::thesis()
                    ? "the thesis protocol does not recognise this robot (the head heard " +
                          std::to_string(outcome.unrecognisedLegCount.value_or(0)) +
                          " limbs; it knows 2, 3 and 4): use --protocol tree"
                    : "the " + outcome.protocol.name() + " protocol found no configuration for this robot");
  std::vector<GaitTable::Key> keys;
  std::map<GaitTable::Key, size_t> owner;
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    const auto& key = outcome.modules[i].key;
    if (!key) throw Error("module " + std::to_string(i) + " gets no gait-table key from the protocol");
    if (outcome.protocol.definition().uniqueKeys())
      if (const auto [it, inserted] = owner.emplace(*key, i); !inserted)
        throw Error("modules " + std::to_string(it->second) + " and " + std::to_string(i) + " got the same key " +
                    std::to_string(*key) + " (a hash collision: please report this robot)");
    keys.push_back(*key);
  }
  return keys;
}

void checkGaitLibraryCovers(const ProtocolOutcome& outcome, const GaitLibrary& gaits, const std::string& source) {
  if (!outcome.configuration) return;  // nothing to look up: the modules will hold still
  const auto config = *outcome.configuration;
  if (gaits.protocol != outcome.protocol)
    throw Error({source, 0}, "the gait folder is keyed for the " + protocolName(gaits.protocol) +
                                 " protocol, not the " + protocolName(outcome.protocol) + " protocol (--protocol " +
                                 protocolName(gaits.protocol) + ", or another --gaits)");
  const auto table = gaits.tables.find(config);
  if (table == gaits.tables.end()) {
    if (outcome.protocol.usesIndex()) return;
    throw Error({source, 0}, "no gait table for configuration " + std::to_string(config) + " (" +
                                 configurationText(outcome.protocol, config) + "): expected T" +
                                 std::to_string(config) + ".txt");
  }
  if (!gaits.frequencies.find(config))
    throw Error({source, 0}, "the frequency table has no row for configuration " + std::to_string(config) + " (" +
                                 configurationText(outcome.protocol, config) + ")");
  const auto file = gaits.tableSources.find(config);
  const std::string tableName =
      file != gaits.tableSources.end() ? file->second.filename().string() : "T" + std::to_string(config) + ".txt";
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    const auto& m = outcome.modules[i];
    if (m.key && !table->second.contains(*m.key))
      throw Error({source, 0}, "module " + std::to_string(i) + " (" + roleName(m.role) + ") will look up key " +
                                   std::to_string(*m.key) + ", which " + tableName + " lacks");
  }
}

}  // namespace hormodular
