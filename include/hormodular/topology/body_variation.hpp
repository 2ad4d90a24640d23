// SPDX-License-Identifier: GPL-3.0-or-later
// Variation of bodies (docs/bodies.md): random bodies, mutations and crossover of robot trees, for
// body evolution. Module 0 is the root of every body; a body is a tree of modules, each but the
// root bolted by one of its connectors to a free connector of its parent. Every body these functions
// return is a valid robot (RobotDescription::validate), uses no connector twice, is within its
// limits and has no two module boxes overlapping at rest (findModuleOverlap finds nothing). The same
// arguments give the same body on every platform (PortableRandom).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hormodular/topology/module_geometry.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular {

// How big a body may be: modules in [minModules, maxModules] (at most kMaxBodyModules) and at
// most maxDepth connections from module 0 to any module.
struct BodyLimits {
  int minModules = 2;
  int maxModules = 12;
  int maxDepth = 12;
  // Throws Error naming `context` (the flag or argument, e.g. "--modules") for MIN > MAX, a count
  // below 1 or above kMaxBodyModules, or a depth below 1 or above kMaxBodyModules (a body of one
  // module has depth 0: any depth is fine for it).
  void validate(const std::string& context) const;
  // Why `robot` is outside the limits ("13 modules, more than the 12 of --modules"), or "" when it is
  // within them.
  std::string violation(const RobotDescription& robot, const std::string& context) const;
  bool operator==(const BodyLimits&) const = default;
};

// The simulator's bound (hormodular/sim/mjcf.hpp kMaxSimulatedModules).
inline constexpr int kMaxBodyModules = 250;

// "MIN:MAX" (or one number N for N:N) into the module counts of `limits`; throws Error naming
// `option` for anything else (not whole, MIN > MAX, 0, above kMaxBodyModules, nan, inf).
void parseModuleRange(const std::string& text, const std::string& option, BodyLimits& limits);

enum class BodyOperator { Add, Remove, Turn, Move, Crossover };
inline constexpr std::array<BodyOperator, 4> kBodyMutations = {BodyOperator::Add, BodyOperator::Remove,
                                                               BodyOperator::Turn, BodyOperator::Move};
// "add" (a module at a free connector, by a random one of its connectors and mating rotation),
// "remove" (a leaf or a subtree, never module 0), "turn" (a module's mating rotation with its parent
// by a quarter turn, either way), "move" (a subtree to another free connector), "crossover" (a
// subtree of the first parent replaced by a subtree of the second).
std::string_view name(BodyOperator op);
// The operator of a name; throws Error naming `context` and the known names for another word.
BodyOperator parseBodyOperator(const std::string& text, const std::string& context);

struct BodyChild {
  RobotPtr robot;
  BodyOperator operation = BodyOperator::Add;
};

// A random body within `limits`: its module count drawn uniformly in [minModules, maxModules], then
// grown as randomTreeDraft grows one (hormodular/topology/random_robot.hpp) but never deeper than
// maxDepth. Named `name`. Throws Error when no body of that count fits within the depth (say
// 12 modules within depth 1).
RobotPtr randomBody(std::uint64_t seed, const BodyLimits& limits, const ModuleShape& module, const std::string& name);

// A child of `parent` by one of `operators` (drawn uniformly, then the operator's choices drawn;
// a draw that gives an invalid or out-of-limits body is drawn again, up to a bounded number of
// attempts over all operators). nullopt when no attempt gives a valid body (e.g. a one-module parent
// with maxModules 1). The child is named `name`; its modules are numbered breadth first from module
// 0, children in connector order (front, right, back, left); module 0 keeps the parent's orientation
// (so the child lies on the ground as the parent does). Throws Error for no operators or for
// Crossover among them (crossoverBodies takes two parents).
std::optional<BodyChild> mutateBody(const RobotDescription& parent, std::uint64_t seed, const BodyLimits& limits,
                                    const ModuleShape& module, const std::string& name,
                                    const std::vector<BodyOperator>& operators = {kBodyMutations.begin(),
                                                                                  kBodyMutations.end()});

// A child of `first` with one of its subtrees (never module 0 itself) replaced by a subtree of
// `second` (never its module 0), bolted where the replaced one was, by the connector it hung from in
// `second` and its mating rotation there; module 0 keeps the orientation it has in `first`. Drawn
// again when the child overlaps or breaks the limits;
// nullopt when no attempt works (e.g. a parent of one module).
std::optional<BodyChild> crossoverBodies(const RobotDescription& first, const RobotDescription& second,
                                         std::uint64_t seed, const BodyLimits& limits, const ModuleShape& module,
                                         const std::string& name);

// Connections from module 0 to the module farthest from it.
int bodyDepth(const RobotDescription& robot);
// Modules with one connection (the tree's leaves; module 0 counts when it has one connection); 0 for
// a body of one module.
int limbCount(const RobotDescription& robot);

}  // namespace hormodular
