// SPDX-License-Identifier: GPL-3.0-or-later
// The <equality> and <contact> sections of a robot's MJCF (mjcf.cpp writes the rest): the welds of
// its switchable bolts, and either every pair of geoms MuJoCo must test (listed pairs) or the body
// pairs its broad phase must skip. Internal to the sim package.
#pragma once

#include <array>
#include <sstream>
#include <string>
#include <vector>

#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/sim/mjcf.hpp"
#include "hormodular/sim/settings.hpp"
#include "hormodular/topology/module_geometry.hpp"
#include "topology/placement.hpp"

namespace hormodular::mjcf {

inline std::string vec(const Vec3& v) {
  return formatNumber(v[0]) + " " + formatNumber(v[1]) + " " + formatNumber(v[2]);
}

struct TreeNode {
  int parent = -1;              // module this one hangs from in the kinematic tree (-1: the root)
  Connector parentConnector{};  // on the parent
  Connector ownConnector{};     // on this module
  Frame relative;               // this module in the parent's frame
  std::vector<int> children;
};

class ContactSections {
 public:
  // `tree` and `world`: each module's place in the kinematic forest and in the world, by index.
  ContactSections(const RobotDescription& robot, const SimulationSettings& settings, const std::vector<TreeNode>& tree,
                  const std::vector<Frame>& world, const std::vector<SwitchableBolt>& bolts)
      : robot_(robot), settings_(settings), module_(settings.module), tree_(tree), world_(world), bolts_(bolts) {}

  void emitBolts(std::ostringstream& out) const;
  void emitExclusions(std::ostringstream& out) const;
  // `groundGeoms` pair with every box, with `groundFriction` (attributes, may be empty).
  void emitPairs(std::ostringstream& out, const std::vector<std::string>& groundGeoms,
                 const std::string& groundFriction) const;

 private:
  bool bolted(const ModuleDescription& a, int b) const;
  static std::array<double, 4> quaternionOf(const Rotation& r);
  int rigidGroup(int module, module_geometry::Half half) const;
  Vec3 boxCentre(int module, module_geometry::Half half) const;
  bool neverMeetAcrossOneHinge(int a, module_geometry::Half ha, int b, module_geometry::Half hb) const;

  const RobotDescription& robot_;
  const SimulationSettings& settings_;
  const ModuleShape& module_;
  const std::vector<TreeNode>& tree_;
  const std::vector<Frame>& world_;
  const std::vector<SwitchableBolt>& bolts_;
};

}  // namespace hormodular::mjcf
