// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/robot_description.hpp"

#include <algorithm>
#include <numeric>
#include <queue>
#include <sstream>

namespace hormodular {

namespace {

// " (line N)" / " at line N" for what a file wrote; nothing for a draft made in code (line 0).
std::string lineNote(int line, const char* form = " (line %)") {
  if (line <= 0) return "";
  std::string text = form;
  return text.replace(text.find('%'), 1, std::to_string(line));
}

std::string moduleConnector(int module, Connector c) {
  return "module " + std::to_string(module) + "'s " + std::string(hormodular::name(c));
}

class DisjointSets {
 public:
  explicit DisjointSets(size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  size_t find(size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  bool unite(size_t a, size_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    parent_[b] = a;
    return true;
  }

 private:
  std::vector<size_t> parent_;
};

}  // namespace

int ModuleDescription::usedConnectors() const {
  return static_cast<int>(
      std::count_if(connections.begin(), connections.end(), [](const auto& c) { return c.has_value(); }));
}

namespace {

// The error for a line of the robot file (or of the draft made in code).
class Failure {
 public:
  explicit Failure(const std::string& file) : file_(file) {}
  Error operator()(int line, const std::string& message) const { return Error(SourceLocation{file_, line}, message); }

 private:
  const std::string& file_;
};

using DraftModules = std::vector<const RobotDraft::DraftModule*>;  // by joint index
using DraftConnectionsAt = std::vector<std::array<const RobotDraft::DraftConnection*, kConnectorCount>>;
using Modules = std::vector<ModuleDescription>;

// Joint indices: unique and exactly 0..n-1.
DraftModules draftModulesByIndex(const RobotDraft& draft, const Failure& fail) {
  const int n = static_cast<int>(draft.modules.size());
  DraftModules byIndex(static_cast<size_t>(n), nullptr);
  for (const auto& m : draft.modules) {
    if (m.index < 0 || m.index >= n) {
      std::vector<bool> present(static_cast<size_t>(n), false);
      for (const auto& other : draft.modules)
        if (other.index >= 0 && other.index < n) present[static_cast<size_t>(other.index)] = true;
      const auto missing = std::find(present.begin(), present.end(), false) - present.begin();
      throw fail(m.line, "joint index " + std::to_string(m.index) + " is out of range: a robot of " +
                             std::to_string(n) + " modules uses joints 0.." + std::to_string(n - 1) + " (joint " +
                             std::to_string(missing) + " is missing)");
    }
    auto& slot = byIndex[static_cast<size_t>(m.index)];
    if (slot)
      throw fail(m.line,
                 "duplicate joint index " + std::to_string(m.index) + lineNote(slot->line, " (first used at line %)"));
    slot = &m;
  }
  return byIndex;
}

// Each connector holds at most one connection, to an existing other module.
DraftConnectionsAt readConnections(const DraftModules& byIndex, Modules& modules, const Failure& fail) {
  const int n = static_cast<int>(byIndex.size());
  DraftConnectionsAt draftAt(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto& draftModule = *byIndex[static_cast<size_t>(i)];
    auto& module = modules[static_cast<size_t>(i)];
    module.index = i;
    module.line = draftModule.line;
    std::array<const RobotDraft::DraftConnection*, kConnectorCount> first{};
    for (const auto& c : draftModule.connections) {
      if (const auto* earlier = first[code(c.local)])
        throw fail(c.line, "two modules on one connector: " + moduleConnector(i, c.local) +
                               " connector is already used" + lineNote(earlier->line, " at line %") + " (by module " +
                               std::to_string(earlier->module) + ")");
      first[code(c.local)] = &c;
      if (c.module < 0 || c.module >= n)
        throw fail(c.line, moduleConnector(i, c.local) + " connector is connected to module " +
                               std::to_string(c.module) + ", which does not exist (modules are 0.." +
                               std::to_string(n - 1) + ")");
      if (c.module == i) throw fail(c.line, moduleConnector(i, c.local) + " connector is connected to its own module");
      if (c.declaredRotation && (*c.declaredRotation < 0 || *c.declaredRotation >= kRotationCount))
        throw fail(c.line,
                   "orientation=\"" + std::to_string(*c.declaredRotation) + "\" must be 0, 1, 2 or 3 (quarter turns)");
      module.connections[code(c.local)] = Connection{c.local, c.module, c.remote, 0, c.line};
      draftAt[static_cast<size_t>(i)][code(c.local)] = &c;
    }
  }
  return draftAt;
}

// Structure first: every connection reciprocated, no loop, one connected tree.
void checkTree(const DraftModules& byIndex, const Modules& modules, const Failure& fail) {
  const int n = static_cast<int>(byIndex.size());
  DisjointSets components(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    for (const auto& c : byIndex[static_cast<size_t>(i)]->connections) {
      const auto& back = modules[static_cast<size_t>(c.module)].at(c.remote);
      const std::string here = moduleConnector(i, c.local);
      const std::string there = moduleConnector(c.module, c.remote);
      if (!back)
        throw fail(c.line, here + " connector is bolted to " + there + " connector, but module " +
                               std::to_string(c.module) + " does not list that connection (its " +
                               std::string(hormodular::name(c.remote)) + " connector is free)");
      if (back->module != i)
        throw fail(c.line, "two modules on one connector: " + here + " connector and " +
                               moduleConnector(back->module, back->local) + " connector both claim " + there +
                               " connector" + lineNote(back->line));
      if (back->remote != c.local)
        throw fail(c.line, here + " connector is bolted to " + there + " connector, but module " +
                               std::to_string(c.module) + " says its " + std::string(hormodular::name(c.remote)) +
                               " connector is bolted to module " + std::to_string(i) + "'s " +
                               std::string(hormodular::name(back->remote)) + " connector" + lineNote(back->line));
      if (i < c.module && !components.unite(static_cast<size_t>(i), static_cast<size_t>(c.module)))
        throw fail(c.line,
                   "the connection " + here + " -> " + there + " closes a loop: robots must be trees of modules");
    }
  }
  std::vector<int> unreachable;
  for (int i = 1; i < n; ++i)
    if (components.find(static_cast<size_t>(i)) != components.find(0)) unreachable.push_back(i);
  if (!unreachable.empty()) {
    std::ostringstream list;
    for (size_t k = 0; k < unreachable.size(); ++k) list << (k ? ", " : "") << unreachable[k];
    throw fail(modules[static_cast<size_t>(unreachable.front())].line,
               "the robot is not connected: module(s) " + list.str() + " cannot be reached from module 0");
  }
}

struct Placement {
  std::vector<bool> placed;
  // The line of the placing connection; none for module 0 placed by default.
  std::vector<std::optional<int>> placedThrough;
};

// Orientations left out: placed breadth-first from the modules that have one (module 0 when none
// has), through connections whose mating rotation is written on either side.
Placement placeOrientations(const DraftModules& byIndex, const DraftConnectionsAt& draftAt, Modules& modules) {
  const int n = static_cast<int>(byIndex.size());
  Placement placement{std::vector<bool>(static_cast<size_t>(n), false),
                      std::vector<std::optional<int>>(static_cast<size_t>(n))};
  auto& placed = placement.placed;
  std::queue<int> toVisit;
  for (int i = 0; i < n; ++i)
    if (const auto& given = byIndex[static_cast<size_t>(i)]->orientation) {
      modules[static_cast<size_t>(i)].orientation = *given;
      placed[static_cast<size_t>(i)] = true;
      toVisit.push(i);
    }
  if (toVisit.empty()) {
    placed[0] = true;
    toVisit.push(0);
  }
  while (!toVisit.empty()) {
    const int i = toVisit.front();
    toVisit.pop();
    const Rotation world = modules[static_cast<size_t>(i)].orientation.rotation();
    for (const auto& c : byIndex[static_cast<size_t>(i)]->connections) {
      if (placed[static_cast<size_t>(c.module)]) continue;
      const auto* back = draftAt[static_cast<size_t>(c.module)][code(c.remote)];
      std::optional<Rotation> remoteWorld;
      if (c.declaredRotation)
        remoteWorld = world * matingRotation(c.local, c.remote, *c.declaredRotation);
      else if (back->declaredRotation)
        remoteWorld = world * matingRotation(c.remote, c.local, *back->declaredRotation).transposed();
      if (!remoteWorld) continue;
      modules[static_cast<size_t>(c.module)].orientation = orientationOf(*remoteWorld);
      placement.placedThrough[static_cast<size_t>(c.module)] = c.declaredRotation ? c.line : back->line;
      placed[static_cast<size_t>(c.module)] = true;
      toVisit.push(c.module);
    }
  }
  return placement;
}

// The robot is a connected tree, so an unplaced module has a connection to a placed one; name the
// lowest-numbered such module and the connection that needs an orientation attribute.
void requireAllPlaced(const DraftModules& byIndex, const std::vector<bool>& placed, const Failure& fail) {
  for (size_t i = 0; i < byIndex.size(); ++i) {
    if (placed[i]) continue;
    for (const auto& c : byIndex[i]->connections)
      if (placed[static_cast<size_t>(c.module)])
        throw fail(c.line, "module " + std::to_string(i) + " has no <Orientation> and nothing places it: its " +
                               std::string(hormodular::name(c.local)) + " connection to module " +
                               std::to_string(c.module) +
                               " has no orientation attribute on either side; add "
                               "orientation=\"0..3\" (the mating rotation) here, or an <Orientation> to module " +
                               std::to_string(i));
  }
}

// Geometry: the orientations must allow the declared faces to be bolted, with the declared rotation.
void setConnectionRotations(const DraftModules& byIndex, const Placement& placement, Modules& modules,
                            const Failure& fail) {
  // How a module's orientation came about, for messages about orientations the user did not write.
  auto orientationText = [&](int module) {
    std::string text = modules[static_cast<size_t>(module)].orientation.toString();
    if (byIndex[static_cast<size_t>(module)]->orientation) return text;
    const auto& through = placement.placedThrough[static_cast<size_t>(module)];
    if (!through) return text + ", by default";
    if (*through <= 0) return text + ", placed through its connections";
    return text + ", placed through line " + std::to_string(*through);
  };
  const int n = static_cast<int>(byIndex.size());
  for (int i = 0; i < n; ++i) {
    auto& module = modules[static_cast<size_t>(i)];
    for (const auto& c : byIndex[static_cast<size_t>(i)]->connections) {
      const auto& remote = modules[static_cast<size_t>(c.module)];
      const std::string here = moduleConnector(i, c.local);
      const std::string there = moduleConnector(c.module, c.remote);
      const auto rotation = relativeRotation(c.local, module.orientation, remote.orientation);
      const Rotation relative = module.orientation.rotation().transposed() * remote.orientation.rotation();
      if (!rotation || relative != matingRotation(c.local, c.remote, *rotation))
        throw fail(c.line, "orientations contradict the connection: module " + std::to_string(i) + " (" +
                               orientationText(i) + ") and module " + std::to_string(c.module) + " (" +
                               orientationText(c.module) + ") cannot have " + here + " and " + there +
                               " faces bolted together");
      if (c.declaredRotation && *c.declaredRotation != *rotation)
        throw fail(c.line, "orientation=\"" + std::to_string(*c.declaredRotation) + "\" on " + here +
                               " connector contradicts the module orientations, which give rotation " +
                               std::to_string(*rotation) + " (module " + std::to_string(i) + ": " + orientationText(i) +
                               "; module " + std::to_string(c.module) + ": " + orientationText(c.module) + ")");
      module.connections[code(c.local)]->rotation = *rotation;
    }
  }
}

void assignLocalIds(Modules& modules) {
  for (auto& module : modules) {
    ConnectorLinks links;
    for (const auto& c : module.connections)
      if (c) links[code(c->local)] = ConnectorLink{c->remote, c->rotation};
    module.localId = LocalId::fromLinks(links);
  }
}

}  // namespace

RobotPtr RobotDescription::validate(const RobotDraft& draft) {
  const Failure fail(draft.sourceFile);
  if (draft.modules.empty()) throw fail(draft.line, "the robot has no <Module>");
  const DraftModules byIndex = draftModulesByIndex(draft, fail);

  auto description = std::shared_ptr<RobotDescription>(new RobotDescription());
  description->name_ = draft.name;
  description->sourceFile_ = draft.sourceFile;
  description->gaitTableFolder_ = draft.gaitTableFolder;
  description->frequencyTable_ = draft.frequencyTable;
  description->serialPort_ = draft.serialPort;
  Modules& modules = description->modules_;
  modules.resize(byIndex.size());

  const DraftConnectionsAt draftAt = readConnections(byIndex, modules, fail);
  checkTree(byIndex, modules, fail);
  const Placement placement = placeOrientations(byIndex, draftAt, modules);
  requireAllPlaced(byIndex, placement.placed, fail);
  setConnectionRotations(byIndex, placement, modules, fail);
  assignLocalIds(modules);
  return description;
}

}  // namespace hormodular
