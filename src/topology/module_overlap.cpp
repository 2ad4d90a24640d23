// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/module_overlap.hpp"

#include <cmath>
#include <vector>

#include "hormodular/error.hpp"
#include "hormodular/numbers.hpp"
#include "topology/placement.hpp"

namespace hormodular {

namespace {}  // namespace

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
