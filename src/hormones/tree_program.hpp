// SPDX-License-Identifier: GPL-3.0-or-later
// The tree protocol (`--protocol tree`): any tree of identical modules recognises which robot it
// is and gives every module a key of its own, from local information only.
//
//  1. Pings, as the thesis: every module learns its used connectors, what they are bolted to and
//     the mating rotations (its local ID).
//  2. Subtree hormones flow inwards from the leaves: a module that has heard one from every used
//     connector but c sends out of c the canonical hash of its side of the tree (its connectors,
//     the connectors and rotations they are bolted with, the hashes it heard) and that side's
//     height. Every directed connection carries one once the side behind it is complete.
//  3. A module that has heard from every used connector knows the height of every branch and so
//     whether it is the tree's centre (the two largest branch depths equal) or one of its two
//     centres (they differ by one; the other centre is across the largest branch). The centre is
//     the root. Of two centres the root is the one whose (side hash, connector, rotation,
//     orientation) is smaller: the two halves of a symmetric robot differ at least in how they
//     lie (their IMUs), so the tie is broken by the physical robot, whatever the file's numbering.
//  4. The root computes the configuration signature (the hash of the whole labelled tree rooted at
//     the centre; for two centres, of both halves in sorted order) and sends TreeHead hormones
//     outwards with its key; each module's key is the hash of its parent's key and the connection
//     it hangs from, so it names the module's physical place.
// Subtree hormones reach the centre after `radius` steps and TreeHead hormones the farthest module
// after `radius` more: 2·radius communication steps after the local IDs (thesis' counting).
// Payloads: Subtree 10 bytes, TreeHead 16 bytes, Ping 3 bytes (and Phase 2 bytes with cpg).
//
// The default gait (a configuration with no table; ModuleProgramSetup::defaultGait) and
// `--gait-model rule:FILE`: a module rule (gait/module_rule.hpp) every module evaluates on its
// place (RulePlace: what the pings, Subtree and TreeHead hormones told it). The root's phase is 0;
// a module's is its parent's (carried in the TreeHead) plus its rule's lag, through the run's gait model.
//
// Every hormone is sent again every step and every value is the sender's whole current answer, so
// the protocol needs no sequence numbers: a lost hormone is replaced by the next, a duplicate or a
// late one says what was already known, and when the robot changes (a part comes off or on, a
// neighbour fails) the new answers overwrite the old within 2·radius steps of the change being
// noticed. A connector counts as used until kLinkTimeoutSteps steps pass without a ping on it.
// In the ideal lock-step transport none of this changes a step count.
#pragma once

#include "hormodular/hormones/module_program.hpp"

namespace hormodular {

class TreeProgram final : public ModuleProgram {
 public:
  explicit TreeProgram(const ModuleProgramSetup& setup);

  void communicate(ModulePorts& ports, const ModuleClock& clock, const ModuleSensors& sensors) override;
  double control(const ModuleClock& clock, const ModuleSensors& sensors) override;
  ModuleStatus status() const override;
  std::optional<double> sharedPhase(double time) const override { return gait_.sharedPhase(time); }

 private:
  using Link = PingLink;
  struct Branch {
    std::uint64_t hash;
    int height;
  };

  void readPings(const ModulePorts& ports, long step);
  std::uint64_t sideHash(std::optional<Connector> excluded) const;
  void findRoot(ModulePorts& ports);
  void followTreeHead(ModulePorts& ports);
  void setParameters(const ModuleClock& clock);
  RulePlace childPlace(Connector in) const;
  const ModuleRule& rule() const;  // the run's rule:FILE, else the default gait's

  ModuleProgramSetup setup_;
  Orientation imu_;
  bool imuTrusted_ = true;
  std::array<std::optional<Link>, kConnectorCount> links_;
  std::array<std::optional<Branch>, kConnectorCount> branches_;
  std::array<long, kConnectorCount> lastPing_{};
  int usedCount_ = 0;
  std::optional<LocalId> localId_;
  bool root_ = false;
  std::optional<std::uint64_t> signature_;
  std::optional<GaitTable::Key> key_;
  std::uint16_t defaultPhase_ = 0;  // 1/65536 turns: the rule's phase
  std::optional<RulePlace> place_;
  std::optional<long> discoveredStep_;
  ModuleGait gait_;
};

namespace tree_protocol {
// The root's key, and a module's key from its parent's and the connection it hangs from.
GaitTable::Key rootKey();
GaitTable::Key childKey(GaitTable::Key parent, Connector parentConnector, Connector ownConnector, int rotation);
// A module's phase (1/65536 turns) from its parent's and its rule's lag to it.
std::uint16_t childPhase(std::uint16_t parent, double lagDeg);
}  // namespace tree_protocol

}  // namespace hormodular
