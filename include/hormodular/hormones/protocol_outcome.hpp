// SPDX-License-Identifier: GPL-3.0-or-later
// The protocol run alone (no physics) and what is checked of its outcome before a run: that the
// modules agree on one robot, that every key has its gait table.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hormodular/hormones/gait_library.hpp"
#include "hormodular/hormones/module_program.hpp"
#include "hormodular/hormones/transport_settings.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

// Runs the protocol alone (no physics) until every module has its key (or a step limit) and
// returns each module's final state: what the protocol produces for this robot. Used to check the
// gait tables before a run, to key evolved gaits and by `discover`.
struct ProtocolOutcome {
  Protocol protocol = Protocol::thesis();
  std::vector<ModuleStatus> modules;
  std::vector<std::optional<long>> keySteps;   // the step from which each module holds the key it ends with
  std::optional<std::uint64_t> configuration;  // the one the head (root) found; none with several heads
  std::optional<int> headModule;               // the first head
  std::vector<int> heads;                      // every module acting as the head (more than one: not recognised)
  // Lock-step: the statuses stopped changing within the run. Concurrent: every module ended with
  // the key and configuration of the lossless run, and nothing changed in the run's last quarter.
  bool settled = true;
  std::vector<int> disagreeing;  // concurrent: the modules whose key or configuration the lossless run does not give
  std::optional<int> unrecognisedLegCount;  // thesis
  std::optional<long> discoverySteps;       // from all local IDs to the last key (or parameters, with gaits)
  std::optional<long> discoveryCompleteStep;
  std::size_t maxPayloadBytes = 0;
  // Concurrent dry runs: the first step in which every module held the key (and configuration) it
  // ends with; discoveryCompleteStep is the step after which none changed again (a neighbour that
  // dropped out for a moment under heavy loss makes the two differ).
  std::optional<long> firstCompleteStep;
};
ProtocolOutcome runProtocolDry(const RobotPtr& robot, const ModuleProgramSetup& setup,
                               const TransportSettings& transport = {});
// A lock-step dry run ends when the statuses settle, or after this many communication steps.
inline long dryRunStepLimit(const RobotDescription& robot) {
  return 4L * robot.moduleCount() + 20;
}

// In concurrent mode the dry run lasts this many communication periods per module of the robot
// (plus five modules' worth): far more than the ideal 2·radius + 1. Its discovery step is the one
// after which no module's key changes again within that horizon.
inline constexpr long kConcurrentDryPeriodsPerModule = 20;
inline long concurrentDryRunPeriods(const RobotDescription& robot) {
  return kConcurrentDryPeriodsPerModule * (robot.moduleCount() + 5);
}

// "module 3", "modules 0 and 5", "modules 0, 1 and 2".
std::string modulesText(const std::vector<int>& modules);
// "modules 0 and 5 both act as the head", for outcomes with several heads.
std::string severalHeadsText(const ProtocolOutcome& outcome);

// Throws Error when the modules would not agree on one robot: several heads, or statuses that did
// not settle (the thesis protocol on a tree it was not made for). No head at all is not an error
// here: the modules hold still.
void checkProtocolAgrees(const ProtocolOutcome& outcome, const RobotDescription& robot);

// The keys the protocol gives, by module index: throws Error when the protocol does not recognise
// the robot (thesis: no head or several), did not settle, or two modules got the same key (tree).
std::vector<GaitTable::Key> protocolKeys(const ProtocolOutcome& outcome, const RobotDescription& robot);

// Throws Error naming the module and key when a key the protocol produces is missing from a
// table the library has. A tree-protocol configuration with no table at all is not an error (the
// modules will hold still; see unknownConfigurationMessage()).
void checkGaitLibraryCovers(const ProtocolOutcome& outcome, const GaitLibrary& gaits, const std::string& source);

// The configuration as people read it: the thesis configuration's name, or the tree signature.
std::string configurationText(Protocol protocol, std::uint64_t configuration);

}  // namespace hormodular
