// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/wiring.hpp"

#include <algorithm>
#include <limits>
#include <queue>
#include <string>

namespace hormodular {

namespace {

// Hops from `from` to every module.
std::vector<int> hopsFrom(const RobotDescription& robot, int from) {
  std::vector<int> hops(static_cast<size_t>(robot.moduleCount()), -1);
  std::queue<int> queue;
  hops[static_cast<size_t>(from)] = 0;
  queue.push(from);
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop();
    for (const auto& c : robot.module(i).connections)
      if (c && hops[static_cast<size_t>(c->module)] < 0) {
        hops[static_cast<size_t>(c->module)] = hops[static_cast<size_t>(i)] + 1;
        queue.push(c->module);
      }
  }
  return hops;
}

}  // namespace

int kinematicRoot(const RobotDescription& robot) {
  int best = 0, bestReach = std::numeric_limits<int>::max();
  for (int i = 0; i < robot.moduleCount(); ++i) {
    const auto hops = hopsFrom(robot, i);
    const int reach = *std::max_element(hops.begin(), hops.end());
    if (reach < bestReach) {
      best = i;
      bestReach = reach;
    }
  }
  return best;
}

Wiring::Wiring(const RobotDescription& robot) {
  for (const auto& m : robot.modules()) {
    connections_.push_back(m.connections);
    orientations_.push_back(m.orientation);
  }
}

namespace {
std::string place(int module, Connector c) {
  return "module " + std::to_string(module) + " " + std::string(name(c));
}
}  // namespace

Connection Wiring::detach(int module, Connector c) {
  auto& slot = connections_.at(static_cast<size_t>(module))[code(c)];
  if (!slot) throw Error("cannot detach " + place(module, c) + ": nothing is bolted there");
  const Connection gone = *slot;
  slot.reset();
  connections_.at(static_cast<size_t>(gone.module))[code(gone.remote)].reset();
  return gone;
}

void Wiring::attach(int module, Connector c, int other, Connector otherConnector, int rotation) {
  if (module < 0 || module >= moduleCount() || other < 0 || other >= moduleCount())
    throw Error("cannot attach: the robot has modules 0 to " + std::to_string(moduleCount() - 1));
  if (rotation < 0 || rotation > 3) throw Error("cannot attach: the mating rotation must be 0, 1, 2 or 3");
  if (at(module, c))
    throw Error("cannot attach to " + place(module, c) + ": it is bolted to module " +
                std::to_string(at(module, c)->module));
  if (at(other, otherConnector))
    throw Error("cannot attach " + place(other, otherConnector) + ": it is bolted to module " +
                std::to_string(at(other, otherConnector)->module));
  const auto part = partOf(other);
  if (std::find(part.begin(), part.end(), module) != part.end())
    throw Error("cannot attach module " + std::to_string(other) + " to module " + std::to_string(module) +
                ": they are already in one part (a robot is a tree)");
  // The part turns as one: the bolted module's new orientation, and the same turn for the rest.
  const Rotation target = orientation(module).rotation() * matingRotation(c, otherConnector, rotation);
  const Rotation turn = target * orientation(other).rotation().transposed();
  for (int m : part) orientations_[static_cast<size_t>(m)] = orientationOf(turn * orientation(m).rotation());
  const int back = relativeRotation(otherConnector, orientation(other), orientation(module)).value_or(0);
  connections_[static_cast<size_t>(module)][code(c)] = Connection{c, other, otherConnector, rotation, 0};
  connections_[static_cast<size_t>(other)][code(otherConnector)] = Connection{otherConnector, module, c, back, 0};
}

std::vector<int> Wiring::partOf(int module) const {
  std::vector<bool> seen(connections_.size(), false);
  std::queue<int> queue;
  seen.at(static_cast<size_t>(module)) = true;
  queue.push(module);
  std::vector<int> part;
  while (!queue.empty()) {
    const int m = queue.front();
    queue.pop();
    part.push_back(m);
    for (const auto& c : connections_[static_cast<size_t>(m)])
      if (c && !seen[static_cast<size_t>(c->module)]) {
        seen[static_cast<size_t>(c->module)] = true;
        queue.push(c->module);
      }
  }
  std::sort(part.begin(), part.end());
  return part;
}

std::vector<int> Wiring::parts() const {
  std::vector<int> of(connections_.size(), -1);
  for (int m = 0; m < moduleCount(); ++m) {
    if (of[static_cast<size_t>(m)] >= 0) continue;
    for (int member : partOf(m)) of[static_cast<size_t>(member)] = m;
  }
  return of;
}

}  // namespace hormodular
