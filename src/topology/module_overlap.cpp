// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/module_overlap.hpp"

#include <cmath>
#include <queue>
#include <vector>

#include "hormodular/error.hpp"
#include "hormodular/numbers.hpp"
#include "topology/placement.hpp"

namespace hormodular {

namespace {

// Every module's frame at rest, placed from module 0 through the connections.
std::vector<Frame> restFrames(const RobotDescription& robot, const ModuleShape& module) {
  const auto n = static_cast<size_t>(robot.moduleCount());
  std::vector<Frame> frames(n);
  std::vector<bool> placed(n, false);
  frames[0].rotation = robot.module(0).orientation.rotation();
  placed[0] = true;
  std::queue<int> queue;
  queue.push(0);
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop();
    for (const auto& c : robot.module(i).connections) {
      if (!c || placed[static_cast<size_t>(c->module)]) continue;
      placed[static_cast<size_t>(c->module)] = true;
      frames[static_cast<size_t>(c->module)] =
          frames[static_cast<size_t>(i)] * matedFrame(module, c->local, c->remote, c->rotation);
      queue.push(c->module);
    }
  }
  return frames;
}

}  // namespace

std::optional<ModuleOverlap> findModuleOverlap(const RobotDescription& robot, const ModuleShape& module) {
  const std::vector<Frame> frames = restFrames(robot, module);
  for (size_t a = 0; a < frames.size(); ++a)
    for (size_t b = a + 1; b < frames.size(); ++b)
      if (const double depth = restOverlapDepth(module, frames[a], frames[b]); depth > kModuleTouchingTolerance)
        return ModuleOverlap{static_cast<int>(a), static_cast<int>(b), depth};
  return std::nullopt;
}

void requireModulesApart(const RobotDescription& robot, const ModuleShape& module) {
  const auto overlap = findModuleOverlap(robot, module);
  if (!overlap) return;
  const auto& later = robot.module(overlap->other);
  const double mm = std::round(overlap->depth * 1e4) / 10;
  throw Error({robot.sourceFile(), later.line},
              "modules " + std::to_string(overlap->module) + " and " + std::to_string(overlap->other) +
                  " overlap at rest (by " + formatNumber(mm) + " mm, " + module.name +
                  " modules): no real robot can be bolted together like this; change a connection or its "
                  "orientation (the mating rotation)");
}

}  // namespace hormodular
