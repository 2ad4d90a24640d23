// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/random_robot.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <stdexcept>
#include <string>

#include "hormodular/topology/module_geometry.hpp"
#include "hormodular/topology/module_overlap.hpp"
#include "hormodular/topology/robot_writer.hpp"
#include "topology/placement.hpp"

namespace hormodular {

namespace {

// Where a module sits at rest (joints at 0): its rotation in the world and its hinge position.
using RestPose = Frame;

// The same mating of faces as the simulation's placement (topology/placement.hpp).
RestPose childPose(const ModuleShape& module, const RestPose& parent, Connector local, Connector remote, int rotation) {
  return parent * matedFrame(module, local, remote, rotation);
}

// The validity check's own test (hormodular/topology/module_overlap.hpp), so every tree drawn passes it.
bool overlap(const ModuleShape& module, const RestPose& a, const RestPose& b) {
  return restOverlapDepth(module, a, b) > kModuleTouchingTolerance;
}

RobotDraft emptyDraft(const std::string& name, int modules) {
  if (modules < 1) throw std::invalid_argument("a robot needs at least one module, not " + std::to_string(modules));
  RobotDraft draft;
  draft.name = name;
  draft.sourceFile = name;
  draft.modules.resize(static_cast<size_t>(modules));
  for (int i = 0; i < modules; ++i) draft.modules[static_cast<size_t>(i)].index = i;
  return draft;
}

void bolt(RobotDraft& draft, int parent, Connector parentConnector, int child, Connector childConnector, int rotation) {
  draft.modules[static_cast<size_t>(parent)].connections.push_back(
      {parentConnector, child, childConnector, rotation, 0});
  draft.modules[static_cast<size_t>(child)].connections.push_back(
      {childConnector, parent, parentConnector, std::nullopt, 0});
}

}  // namespace

RobotDraft randomTreeDraft(int modules, std::uint64_t seed, const ModuleShape& module) {
  RobotDraft draft = emptyDraft("random-tree-" + std::to_string(modules) + "-" + std::to_string(seed), modules);
  PortableRandom random(seed);
  std::vector<RestPose> poses{RestPose{}};
  std::vector<std::array<bool, kConnectorCount>> used(static_cast<size_t>(modules), {false, false, false, false});
  std::vector<int> open{0};  // modules that may still take a new module
  auto freeConnectors = [&](int m) {
    std::vector<Connector> free;
    for (Connector c : kAllConnectors)
      if (!used[static_cast<size_t>(m)][code(c)]) free.push_back(c);
    return free;
  };
  // A free connector where no attachment fits stays blocked for good: more modules only take room.
  std::vector<std::array<bool, kConnectorCount>> blocked(static_cast<size_t>(modules), {false, false, false, false});
  for (int child = 1; child < modules; ++child) {
    bool placed = false;
    while (!placed) {
      if (open.empty()) throw std::runtime_error("randomTree: no room left to bolt module " + std::to_string(child));
      const size_t pick = static_cast<size_t>(random.below(static_cast<int>(open.size())));
      const int parent = open[pick];
      std::vector<Connector> candidates;
      for (Connector c : freeConnectors(parent))
        if (!blocked[static_cast<size_t>(parent)][code(c)]) candidates.push_back(c);
      if (candidates.empty()) {
        open.erase(open.begin() + static_cast<std::ptrdiff_t>(pick));
        continue;
      }
      const Connector parentConnector =
          candidates[static_cast<size_t>(random.below(static_cast<int>(candidates.size())))];
      // Every (child connector, rotation) in a random order; the first that fits is taken.
      std::array<int, kConnectorCount * kRotationCount> attachments{};
      for (int k = 0; k < static_cast<int>(attachments.size()); ++k) attachments[static_cast<size_t>(k)] = k;
      for (int k = static_cast<int>(attachments.size()) - 1; k > 0; --k)
        std::swap(attachments[static_cast<size_t>(k)], attachments[static_cast<size_t>(random.below(k + 1))]);
      for (int attachment : attachments) {
        const Connector childConnector = *connectorFromCode(attachment / kRotationCount);
        const int rotation = attachment % kRotationCount;
        const RestPose pose =
            childPose(module, poses[static_cast<size_t>(parent)], parentConnector, childConnector, rotation);
        if (std::any_of(poses.begin(), poses.end(),
                        [&](const RestPose& other) { return overlap(module, pose, other); }))
          continue;
        bolt(draft, parent, parentConnector, child, childConnector, rotation);
        used[static_cast<size_t>(parent)][code(parentConnector)] = true;
        used[static_cast<size_t>(child)][code(childConnector)] = true;
        poses.push_back(pose);
        open.push_back(child);
        placed = true;
        break;
      }
      if (!placed) blocked[static_cast<size_t>(parent)][code(parentConnector)] = true;
    }
  }
  return draft;
}

RobotPtr randomTree(int modules, std::uint64_t seed, const ModuleShape& module) {
  return RobotDescription::validate(randomTreeDraft(modules, seed, module));
}

RobotDraft snakeDraft(int modules) {
  RobotDraft draft = emptyDraft("snake-" + std::to_string(modules), modules);
  for (int i = 0; i + 1 < modules; ++i) bolt(draft, i, Connector::Front, i + 1, Connector::Back, 0);
  return draft;
}

RobotPtr snake(int modules) {
  return RobotDescription::validate(snakeDraft(modules));
}

RobotPtr renumbered(const RobotDescription& robot, const std::vector<int>& newIndexOf) {
  const int n = robot.moduleCount();
  std::vector<bool> seen(static_cast<size_t>(n), false);
  if (static_cast<int>(newIndexOf.size()) != n)
    throw std::invalid_argument("renumbered: " + std::to_string(newIndexOf.size()) + " new indices for " +
                                std::to_string(n) + " modules");
  for (int index : newIndexOf) {
    if (index < 0 || index >= n || seen[static_cast<size_t>(index)])
      throw std::invalid_argument("renumbered: the new indices are not a permutation of 0.." + std::to_string(n - 1));
    seen[static_cast<size_t>(index)] = true;
  }
  RobotDraft draft = draftOf(robot);
  std::vector<RobotDraft::DraftModule> modules(static_cast<size_t>(n));
  for (auto& m : draft.modules) {
    m.index = newIndexOf[static_cast<size_t>(m.index)];
    for (auto& c : m.connections) c.module = newIndexOf[static_cast<size_t>(c.module)];
    modules[static_cast<size_t>(m.index)] = std::move(m);
  }
  draft.modules = std::move(modules);
  return RobotDescription::validate(draft);
}

std::vector<int> randomPermutation(int n, std::uint64_t seed) {
  std::vector<int> permutation(static_cast<size_t>(std::max(n, 0)));
  for (int i = 0; i < n; ++i) permutation[static_cast<size_t>(i)] = i;
  PortableRandom random(seed);
  for (int i = n - 1; i > 0; --i)
    std::swap(permutation[static_cast<size_t>(i)], permutation[static_cast<size_t>(random.below(i + 1))]);
  return permutation;
}

int treeRadius(const RobotDescription& robot) {
  // Two sweeps find a diameter of a tree; the radius is half of it, rounded up.
  auto farthest = [&](int start) {
    std::vector<int> distance(static_cast<size_t>(robot.moduleCount()), -1);
    std::queue<int> queue;
    distance[static_cast<size_t>(start)] = 0;
    queue.push(start);
    int last = start;
    while (!queue.empty()) {
      last = queue.front();
      queue.pop();
      for (const auto& c : robot.module(last).connections)
        if (c && distance[static_cast<size_t>(c->module)] < 0) {
          distance[static_cast<size_t>(c->module)] = distance[static_cast<size_t>(last)] + 1;
          queue.push(c->module);
        }
    }
    return std::pair{last, distance[static_cast<size_t>(last)]};
  };
  return (farthest(farthest(0).first).second + 1) / 2;
}

}  // namespace hormodular
