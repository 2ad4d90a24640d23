// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/body_variation.hpp"

#include <algorithm>
#include <queue>
#include <utility>

#include "hormodular/error.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/portable_random.hpp"
#include "hormodular/registry.hpp"
#include "hormodular/topology/module_overlap.hpp"
#include "topology/placement.hpp"

namespace hormodular {

namespace {

// Draws of one call before it gives up (over all operators): enough that an operator with any
// valid choice finds one, few enough that a hopeless case answers at once.
constexpr int kAttempts = 64;

constexpr std::array<BodyOperator, 5> kAllOperators = {BodyOperator::Add, BodyOperator::Remove, BodyOperator::Turn,
                                                       BodyOperator::Move, BodyOperator::Crossover};

// A body as a rooted tree: node 0 is module 0; every other node hangs from its parent's
// `parentConnector` by its own `ownConnector`, at `rotation` quarter turns seen from the parent
// (as randomTreeDraft writes it). Nodes are in no particular order: robotOf numbers them.
struct BodyNode {
  int parent = -1;
  Connector parentConnector = Connector::Front;
  Connector ownConnector = Connector::Back;
  int rotation = 0;
};
using BodyTree = std::vector<BodyNode>;

// What the operators ask of a tree: each node's children in connector order, its depth, the
// breadth-first order from node 0 (which misses the nodes of a loop, so it doubles as a check).
struct TreeShape {
  std::vector<std::vector<int>> children;
  std::vector<int> depth;
  std::vector<int> order;
};

size_t at(int index) {
  return static_cast<size_t>(index);
}

int sizeOf(const BodyTree& tree) {
  return static_cast<int>(tree.size());
}

TreeShape shapeOf(const BodyTree& tree) {
  TreeShape shape;
  shape.children.resize(tree.size());
  shape.depth.assign(tree.size(), -1);
  for (int i = 1; i < sizeOf(tree); ++i) shape.children[at(tree[at(i)].parent)].push_back(i);
  for (auto& kids : shape.children)
    std::sort(kids.begin(), kids.end(),
              [&](int a, int b) { return code(tree[at(a)].parentConnector) < code(tree[at(b)].parentConnector); });
  shape.depth[0] = 0;
  shape.order.push_back(0);
  for (size_t k = 0; k < shape.order.size(); ++k)
    for (int child : shape.children[at(shape.order[k])]) {
      shape.depth[at(child)] = shape.depth[at(shape.order[k])] + 1;
      shape.order.push_back(child);
    }
  return shape;
}

BodyTree treeOf(const RobotDescription& robot) {
  BodyTree tree(at(robot.moduleCount()));
  std::vector<bool> reached(tree.size(), false);
  std::queue<int> queue;
  reached[0] = true;
  queue.push(0);
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop();
    for (const auto& c : robot.module(i).connections)
      if (c && !reached[at(c->module)]) {
        reached[at(c->module)] = true;
        tree[at(c->module)] = {i, c->local, c->remote, c->rotation};
        queue.push(c->module);
      }
  }
  return tree;
}

bool usable(const ModuleShape& module, Connector c) {
  return module.sideConnectors || c == Connector::Front || c == Connector::Back;
}

std::vector<Connector> usableConnectors(const ModuleShape& module) {
  std::vector<Connector> connectors;
  for (Connector c : kAllConnectors)
    if (usable(module, c)) connectors.push_back(c);
  return connectors;
}

using ConnectorsInUse = std::array<bool, kConnectorCount>;

ConnectorsInUse inUse(const BodyTree& tree, const TreeShape& shape, int node) {
  ConnectorsInUse used{};
  if (node != 0) used[at(code(tree[at(node)].ownConnector))] = true;
  for (int child : shape.children[at(node)]) used[at(code(tree[at(child)].parentConnector))] = true;
  return used;
}

// Within the limits, one tree from node 0, no connector used twice, no side connector on a module
// without them. Overlaps are robotOf's.
bool fits(const BodyTree& tree, const BodyLimits& limits, const ModuleShape& module) {
  const int n = sizeOf(tree);
  if (n < limits.minModules || n > limits.maxModules) return false;
  const TreeShape shape = shapeOf(tree);
  if (static_cast<int>(shape.order.size()) != n) return false;
  for (int i = 0; i < n; ++i) {
    if (shape.depth[at(i)] > limits.maxDepth) return false;
    ConnectorsInUse used{};
    const auto take = [&](Connector c) { return usable(module, c) && !std::exchange(used[at(code(c))], true); };
    if (i != 0 && !take(tree[at(i)].ownConnector)) return false;
    for (int child : shape.children[at(i)])
      if (!take(tree[at(child)].parentConnector)) return false;
  }
  return true;
}

void bolt(RobotDraft& draft, int parent, Connector parentConnector, int child, Connector childConnector, int rotation) {
  draft.modules[at(parent)].connections.push_back({parentConnector, child, childConnector, rotation, 0});
  draft.modules[at(child)].connections.push_back({childConnector, parent, parentConnector, std::nullopt, 0});
}

// The robot of a tree that fits, modules numbered breadth first (children in connector order),
// module 0 lying as `rootOrientation` (a parent's: its child lies on the ground as it does); nullptr
// when two modules overlap at rest.
RobotPtr robotOf(const BodyTree& tree, const Orientation& rootOrientation, const std::string& name,
                 const ModuleShape& module) {
  const TreeShape shape = shapeOf(tree);
  std::vector<int> number(tree.size(), -1);
  for (size_t k = 0; k < shape.order.size(); ++k) number[at(shape.order[k])] = static_cast<int>(k);
  RobotDraft draft;
  draft.name = name;
  draft.sourceFile = name;
  draft.modules.resize(tree.size());
  for (size_t k = 0; k < draft.modules.size(); ++k) draft.modules[k].index = static_cast<int>(k);
  draft.modules[0].orientation = rootOrientation;
  for (int node : shape.order)
    for (int child : shape.children[at(node)]) {
      const BodyNode& link = tree[at(child)];
      bolt(draft, number[at(node)], link.parentConnector, number[at(child)], link.ownConnector, link.rotation);
    }
  RobotPtr robot = RobotDescription::validate(draft);
  if (findModuleOverlap(*robot, module)) return nullptr;
  return robot;
}

template <class T>
const T& pick(const std::vector<T>& choices, PortableRandom& random) {
  return choices[at(random.below(static_cast<int>(choices.size())))];
}

// For every node, whether it is `root` or below it.
std::vector<bool> subtreeMembers(const TreeShape& shape, int root) {
  std::vector<bool> members(shape.children.size(), false);
  std::vector<int> stack{root};
  while (!stack.empty()) {
    const int node = stack.back();
    stack.pop_back();
    members[at(node)] = true;
    stack.insert(stack.end(), shape.children[at(node)].begin(), shape.children[at(node)].end());
  }
  return members;
}

// The tree without the subtree of `root`, and each old node's new index (-1 for those removed).
std::pair<BodyTree, std::vector<int>> withoutSubtree(const BodyTree& tree, int root) {
  const std::vector<bool> removed = subtreeMembers(shapeOf(tree), root);
  std::vector<int> newIndex(tree.size(), -1);
  BodyTree kept;
  for (size_t i = 0; i < tree.size(); ++i)
    if (!removed[i]) {
      newIndex[i] = sizeOf(kept);
      kept.push_back(tree[i]);
    }
  for (size_t i = 1; i < kept.size(); ++i) kept[i].parent = newIndex[at(kept[i].parent)];
  return {std::move(kept), std::move(newIndex)};
}

// `tree` with the subtree of `donorRoot` in `donor` bolted to `parentConnector` of `parent`, by the
// connector and mating rotation it hung from in `donor`.
BodyTree grafted(BodyTree tree, const BodyTree& donor, int donorRoot, int parent, Connector parentConnector) {
  const TreeShape donorShape = shapeOf(donor);
  std::vector<int> newIndex(donor.size(), -1);
  std::vector<int> stack{donorRoot};
  while (!stack.empty()) {
    const int node = stack.back();
    stack.pop_back();
    newIndex[at(node)] = sizeOf(tree);
    BodyNode copy = donor[at(node)];
    if (node == donorRoot) {
      copy.parent = parent;
      copy.parentConnector = parentConnector;
    } else {
      copy.parent = newIndex[at(copy.parent)];
    }
    tree.push_back(copy);
    stack.insert(stack.end(), donorShape.children[at(node)].begin(), donorShape.children[at(node)].end());
  }
  return tree;
}

std::optional<BodyTree> addModule(BodyTree tree, PortableRandom& random, const BodyLimits& limits,
                                  const ModuleShape& module) {
  if (sizeOf(tree) >= limits.maxModules) return std::nullopt;
  const TreeShape shape = shapeOf(tree);
  const std::vector<Connector> connectors = usableConnectors(module);
  std::vector<std::pair<int, Connector>> freeSlots;
  for (int node = 0; node < sizeOf(tree); ++node) {
    if (shape.depth[at(node)] >= limits.maxDepth) continue;
    const ConnectorsInUse used = inUse(tree, shape, node);
    for (Connector c : connectors)
      if (!used[at(code(c))]) freeSlots.emplace_back(node, c);
  }
  if (freeSlots.empty()) return std::nullopt;
  // A random module first, then one of its free connectors.
  std::vector<int> hosts;
  for (const auto& slot : freeSlots)
    if (hosts.empty() || hosts.back() != slot.first) hosts.push_back(slot.first);
  const int host = pick(hosts, random);
  std::vector<Connector> free;
  for (const auto& slot : freeSlots)
    if (slot.first == host) free.push_back(slot.second);
  const Connector parentConnector = pick(free, random);
  const Connector own = pick(connectors, random);
  tree.push_back({host, parentConnector, own, random.below(kRotationCount)});
  return tree;
}

std::optional<BodyTree> removeSubtree(const BodyTree& tree, PortableRandom& random, const BodyLimits& limits) {
  const TreeShape shape = shapeOf(tree);
  std::vector<int> subtreeSize(tree.size(), 1);
  for (auto k = shape.order.size(); k-- > 1;)
    subtreeSize[at(tree[at(shape.order[k])].parent)] += subtreeSize[at(shape.order[k])];
  std::vector<int> removable;
  for (int node = 1; node < sizeOf(tree); ++node)
    if (sizeOf(tree) - subtreeSize[at(node)] >= limits.minModules) removable.push_back(node);
  if (removable.empty()) return std::nullopt;
  return withoutSubtree(tree, pick(removable, random)).first;
}

std::optional<BodyTree> turnModule(BodyTree tree, PortableRandom& random) {
  if (tree.size() < 2) return std::nullopt;
  BodyNode& node = tree[at(1 + random.below(sizeOf(tree) - 1))];
  node.rotation = (node.rotation + (random.below(2) == 0 ? 1 : kRotationCount - 1)) % kRotationCount;
  return tree;
}

std::optional<BodyTree> moveSubtree(BodyTree tree, PortableRandom& random, const ModuleShape& module) {
  if (tree.size() < 2) return std::nullopt;
  const int moved = 1 + random.below(sizeOf(tree) - 1);
  const TreeShape shape = shapeOf(tree);
  const std::vector<bool> inside = subtreeMembers(shape, moved);
  const std::vector<Connector> connectors = usableConnectors(module);
  // Its own slot is in use, so every target is elsewhere.
  std::vector<std::pair<int, Connector>> targets;
  for (int node = 0; node < sizeOf(tree); ++node) {
    if (inside[at(node)]) continue;
    const ConnectorsInUse used = inUse(tree, shape, node);
    for (Connector c : connectors)
      if (!used[at(code(c))]) targets.emplace_back(node, c);
  }
  if (targets.empty()) return std::nullopt;
  const auto [parent, parentConnector] = pick(targets, random);
  ConnectorsInUse byChildren = inUse(tree, shape, moved);
  byChildren[at(code(tree[at(moved)].ownConnector))] = false;
  std::vector<Connector> own;
  for (Connector c : connectors)
    if (!byChildren[at(code(c))]) own.push_back(c);
  if (own.empty()) return std::nullopt;
  tree[at(moved)] = {parent, parentConnector, pick(own, random), random.below(kRotationCount)};
  return tree;
}

std::optional<BodyTree> mutated(const BodyTree& tree, BodyOperator op, PortableRandom& random, const BodyLimits& limits,
                                const ModuleShape& module) {
  switch (op) {
    case BodyOperator::Add:
      return addModule(tree, random, limits, module);
    case BodyOperator::Remove:
      return removeSubtree(tree, random, limits);
    case BodyOperator::Turn:
      return turnModule(tree, random);
    case BodyOperator::Move:
      return moveSubtree(tree, random, module);
    case BodyOperator::Crossover:
      break;
  }
  return std::nullopt;
}

// A tree of `modules` nodes grown as randomTreeDraft grows one, no node deeper than the limit;
// nullopt when no room is left before it is complete.
std::optional<BodyTree> grownTree(int modules, PortableRandom& random, const BodyLimits& limits,
                                  const ModuleShape& module) {
  const std::vector<Connector> connectors = usableConnectors(module);
  BodyTree tree(1);
  std::vector<Frame> frames(1);
  std::vector<int> depth{0};
  std::vector<ConnectorsInUse> used(1), blocked(1);
  std::vector<int> open{0};  // nodes that may still take a new one
  while (sizeOf(tree) < modules) {
    if (open.empty()) return std::nullopt;
    const size_t slot = at(random.below(static_cast<int>(open.size())));
    const int parent = open[slot];
    std::vector<Connector> candidates;
    for (Connector c : connectors)
      if (!used[at(parent)][at(code(c))] && !blocked[at(parent)][at(code(c))]) candidates.push_back(c);
    if (candidates.empty() || depth[at(parent)] >= limits.maxDepth) {
      open.erase(open.begin() + static_cast<std::ptrdiff_t>(slot));
      continue;
    }
    const Connector parentConnector = pick(candidates, random);
    // Every (own connector, rotation) in a random order; the first that overlaps nothing is taken.
    std::vector<int> attachments(connectors.size() * kRotationCount);
    for (size_t k = 0; k < attachments.size(); ++k) attachments[k] = static_cast<int>(k);
    for (auto k = attachments.size(); k-- > 1;)
      std::swap(attachments[k], attachments[at(random.below(static_cast<int>(k) + 1))]);
    bool placed = false;
    for (int attachment : attachments) {
      const Connector own = connectors[at(attachment / kRotationCount)];
      const int rotation = attachment % kRotationCount;
      const Frame frame = frames[at(parent)] * matedFrame(module, parentConnector, own, rotation);
      if (std::any_of(frames.begin(), frames.end(), [&](const Frame& other) {
            return restOverlapDepth(module, frame, other) > kModuleTouchingTolerance;
          }))
        continue;
      tree.push_back({parent, parentConnector, own, rotation});
      frames.push_back(frame);
      depth.push_back(depth[at(parent)] + 1);
      used[at(parent)][at(code(parentConnector))] = true;
      used.emplace_back()[at(code(own))] = true;
      blocked.emplace_back();
      open.push_back(sizeOf(tree) - 1);
      placed = true;
      break;
    }
    // A free connector where nothing fits stays blocked for good: more modules only take room.
    if (!placed) blocked[at(parent)][at(code(parentConnector))] = true;
  }
  return tree;
}

std::string modulesText(int n) {
  return std::to_string(n) + (n == 1 ? " module" : " modules");
}

NumberRule moduleCountRule() {
  return NumberRule::wholeBetween(1, kMaxBodyModules);
}

}  // namespace

void BodyLimits::validate(const std::string& context) const {
  const std::string range = " (expected " + moduleCountRule().describe() + ")";
  for (const auto& [value, what] :
       {std::pair{minModules, "minimum module count"}, {maxModules, "maximum module count"}})
    if (value < 1 || value > kMaxBodyModules)
      throw Error(context + ": the " + what + " " + std::to_string(value) + " is out of range" + range);
  if (minModules > maxModules)
    throw Error(context + ": the minimum module count " + std::to_string(minModules) + " is above the maximum " +
                std::to_string(maxModules));
  if (maxDepth < 1 || maxDepth > kMaxBodyModules)
    throw Error(context + ": the maximum depth " + std::to_string(maxDepth) + " is out of range" + range);
}

std::string BodyLimits::violation(const RobotDescription& robot, const std::string& context) const {
  const int n = robot.moduleCount();
  if (n > maxModules) return modulesText(n) + ", more than the " + std::to_string(maxModules) + " of " + context;
  if (n < minModules) return modulesText(n) + ", fewer than the " + std::to_string(minModules) + " of " + context;
  if (const int depth = bodyDepth(robot); depth > maxDepth)
    return "depth " + std::to_string(depth) + ", more than the maximum depth " + std::to_string(maxDepth) + " of " +
           context;
  return {};
}

void parseModuleRange(const std::string& text, const std::string& option, BodyLimits& limits) {
  const std::vector<std::string> fields = splitSpec(text);
  const std::vector<SpecParameter> parameters = {{"minimum module count", moduleCountRule(), std::nullopt},
                                                 {"maximum module count", moduleCountRule(), 0.0}};
  const std::vector<double> numbers = parseSpecNumbers(fields, parameters, text, "MIN:MAX or N", option);
  const int low = static_cast<int>(numbers[0]);
  const int high = fields.size() == 1 ? low : static_cast<int>(numbers[1]);
  if (low > high)
    throw Error(option + ": \"" + text + "\": the minimum module count " + std::to_string(low) +
                " is above the maximum " + std::to_string(high) + " (expected MIN:MAX with MIN <= MAX)");
  limits.minModules = low;
  limits.maxModules = high;
}

std::string_view name(BodyOperator op) {
  switch (op) {
    case BodyOperator::Add:
      return "add";
    case BodyOperator::Remove:
      return "remove";
    case BodyOperator::Turn:
      return "turn";
    case BodyOperator::Move:
      return "move";
    case BodyOperator::Crossover:
      return "crossover";
  }
  return "?";
}

BodyOperator parseBodyOperator(const std::string& text, const std::string& context) {
  std::vector<std::string> names;
  for (BodyOperator op : kAllOperators) {
    if (name(op) == text) return op;
    names.emplace_back(name(op));
  }
  throw Error(context + ": \"" + text + "\" is not a body operator (known: " + namesInWords(names) + ")");
}

RobotPtr randomBody(std::uint64_t seed, const BodyLimits& limits, const ModuleShape& module, const std::string& name) {
  limits.validate("the body limits");
  PortableRandom random(seed);
  const int modules = limits.minModules + random.below(limits.maxModules - limits.minModules + 1);
  for (int attempt = 0; attempt < kAttempts; ++attempt)
    if (const auto tree = grownTree(modules, random, limits, module))
      if (RobotPtr robot = robotOf(*tree, Orientation{}, name, module)) return robot;
  throw Error("no body of " + modulesText(modules) + " within a depth of " + std::to_string(limits.maxDepth) +
              " could be grown in " + std::to_string(kAttempts) + " tries (" + module.name + " modules" +
              (module.sideConnectors ? "" : ", which have no side connectors") +
              "): allow a greater depth or fewer modules");
}

std::optional<BodyChild> mutateBody(const RobotDescription& parent, std::uint64_t seed, const BodyLimits& limits,
                                    const ModuleShape& module, const std::string& name,
                                    const std::vector<BodyOperator>& operators) {
  limits.validate("the body limits");
  if (operators.empty()) throw Error("mutating a body: no operators given (add, remove, turn or move)");
  if (std::find(operators.begin(), operators.end(), BodyOperator::Crossover) != operators.end())
    throw Error("mutating a body: crossover takes two parents, it is not a mutation (add, remove, turn or move)");
  const BodyTree tree = treeOf(parent);
  PortableRandom random(seed);
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    const BodyOperator op = pick(operators, random);
    const auto child = mutated(tree, op, random, limits, module);
    if (!child || !fits(*child, limits, module)) continue;
    if (RobotPtr robot = robotOf(*child, parent.module(0).orientation, name, module)) return BodyChild{robot, op};
  }
  return std::nullopt;
}

std::optional<BodyChild> crossoverBodies(const RobotDescription& first, const RobotDescription& second,
                                         std::uint64_t seed, const BodyLimits& limits, const ModuleShape& module,
                                         const std::string& name) {
  limits.validate("the body limits");
  if (first.moduleCount() < 2 || second.moduleCount() < 2) return std::nullopt;
  const BodyTree a = treeOf(first), b = treeOf(second);
  PortableRandom random(seed);
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    const int replaced = 1 + random.below(sizeOf(a) - 1);
    const int donated = 1 + random.below(sizeOf(b) - 1);
    const BodyNode& slot = a[at(replaced)];
    const auto [rest, newIndex] = withoutSubtree(a, replaced);
    const BodyTree child = grafted(rest, b, donated, newIndex[at(slot.parent)], slot.parentConnector);
    if (!fits(child, limits, module)) continue;
    if (RobotPtr robot = robotOf(child, first.module(0).orientation, name, module))
      return BodyChild{robot, BodyOperator::Crossover};
  }
  return std::nullopt;
}

int bodyDepth(const RobotDescription& robot) {
  const TreeShape shape = shapeOf(treeOf(robot));
  return *std::max_element(shape.depth.begin(), shape.depth.end());
}

int limbCount(const RobotDescription& robot) {
  return static_cast<int>(std::count_if(robot.modules().begin(), robot.modules().end(),
                                        [](const auto& m) { return m.usedConnectors() == 1; }));
}

}  // namespace hormodular
