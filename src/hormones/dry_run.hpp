// SPDX-License-Identifier: GPL-3.0-or-later
// What the lock-step dry runs (one thread, or a thread per module) share: when to stop, and who
// the head is.
#pragma once

#include <optional>
#include <vector>

#include "hormodular/hormones/hormone_controller.hpp"
#include "hormodular/hormones/protocol_outcome.hpp"
#include "hormodular/topology/random_robot.hpp"

namespace hormodular {

// A dry run stops once every module has its key (and its parameters, with gaits) and no module's
// status has changed for `quietSteps` steps (twice that when some module has no key), or at `limit`. Stopping at the
// first complete step is not enough: a protocol may still be passing keys around then (the thesis protocol on a tree it
// was not made for), and the keys that count are those the modules end with.
class DryRunWatch {
 public:
  DryRunWatch(size_t modules, bool withGaits, long quietSteps, long limit)
      : withGaits_(withGaits), quietSteps_(quietSteps), limit_(limit), keySteps_(modules), last_(modules) {}

  // After step k with these statuses: whether to run step k + 1.
  bool goOn(long k, const std::vector<ModuleStatus>& statuses) {
    bool complete = true;
    for (size_t i = 0; i < statuses.size(); ++i) {
      const ModuleStatus& s = statuses[i];
      if (s.key != last_[i].key) keySteps_[i] = s.key ? std::optional<long>(k) : std::nullopt;
      if (!(s == last_[i])) lastChange_ = k;
      complete = complete && s.key && (!withGaits_ || s.discoveredStep);
    }
    last_ = statuses;
    settled_ = k >= lastChange_ + quietSteps_;
    // Incomplete but unchanged for twice as long: a module without a key stays without one (a robot
    // the protocol does not recognise holds still).
    const bool stuck = k >= lastChange_ + 2 * quietSteps_;
    return k + 1 < limit_ && !(settled_ && (complete || stuck));
  }
  const std::vector<std::optional<long>>& keySteps() const { return keySteps_; }
  // Whether the statuses had stopped changing when the run ended.
  bool settled() const { return settled_; }

 private:
  bool withGaits_;
  long quietSteps_, limit_;
  std::vector<std::optional<long>> keySteps_;
  std::vector<ModuleStatus> last_;
  long lastChange_ = 0;
  bool settled_ = false;
};

// Discovery needs at most 2·radius + 1 steps after the local IDs (a path of n modules has radius
// n/2); hormones cross the tree in at most 2·radius steps, so that long without a change is settled.
inline long dryRunQuietSteps(const RobotDescription& robot) {
  return 2L * treeRadius(robot) + 2;
}

// Every module acting as the head; the first names the configuration, unless there are several.
inline void nameHeads(ProtocolOutcome& outcome) {
  for (size_t i = 0; i < outcome.modules.size(); ++i) {
    const auto& m = outcome.modules[i];
    if (!m.isHead) continue;
    outcome.heads.push_back(static_cast<int>(i));
    if (!outcome.headModule) {
      outcome.headModule = static_cast<int>(i);
      outcome.configuration = m.configuration;
      outcome.unrecognisedLegCount = m.unrecognisedLegCount;
    }
  }
  if (outcome.heads.size() > 1) outcome.configuration.reset();
}

}  // namespace hormodular
