// SPDX-License-Identifier: GPL-3.0-or-later
#include "sim/mjcf_sections.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hormodular/numbers.hpp"

namespace hormodular::mjcf {

namespace geo = module_geometry;

bool ContactSections::bolted(const ModuleDescription& a, int b) const {
  return std::any_of(a.connections.begin(), a.connections.end(), [b](const auto& c) { return c && c->module == b; }) ||
         std::any_of(bolts_.begin(), bolts_.end(), [&](const SwitchableBolt& bolt) {
           return (bolt.module == a.index && bolt.other == b) || (bolt.module == b && bolt.other == a.index);
         });
}

// A weld holds the two halves in the mated pose: the halves' frames are their modules' frames
// at joint 0, so the pose is the mated frame whatever the joint angles.
void ContactSections::emitBolts(std::ostringstream& out) const {
  if (bolts_.empty()) return;
  out << "  <equality>\n";
  for (size_t k = 0; k < bolts_.size(); ++k) {
    const SwitchableBolt& b = bolts_[k];
    const Frame mated = matedFrame(module_, b.connector, b.otherConnector, b.rotation);
    const auto q = quaternionOf(mated.rotation);
    out << "    <weld name=\"" << boltName(k) << "\" body1=\"" << halfName(b.module, b.connector) << "\" body2=\""
        << halfName(b.other, b.otherConnector) << "\" relpose=\"" << vec(mated.position) << " " << formatNumber(q[0])
        << " " << formatNumber(q[1]) << " " << formatNumber(q[2]) << " " << formatNumber(q[3]) << "\" active=\""
        << (b.boltedAtStart ? "true" : "false") << "\" solref=\"" << formatNumber(2 * settings_.timestep) << " 1\"/>\n";
  }
  out << "  </equality>\n";
}

// A quarter-turn rotation as a unit quaternion (w, x, y, z).
std::array<double, 4> ContactSections::quaternionOf(const Rotation& r) {
  const auto& m = r.m;
  const double trace = m[0][0] + m[1][1] + m[2][2];
  std::array<double, 4> q{};
  if (trace > 0) {
    const double s = 2 * std::sqrt(trace + 1);
    q = {s / 4, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s};
  } else if (m[0][0] >= m[1][1] && m[0][0] >= m[2][2]) {
    const double s = 2 * std::sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]);
    q = {(m[2][1] - m[1][2]) / s, s / 4, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s};
  } else if (m[1][1] >= m[2][2]) {
    const double s = 2 * std::sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]);
    q = {(m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, s / 4, (m[1][2] + m[2][1]) / s};
  } else {
    const double s = 2 * std::sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]);
    q = {(m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, s / 4};
  }
  return q;
}

// MuJoCo's broad phase finds the pairs; these are the ones it must skip.
void ContactSections::emitExclusions(std::ostringstream& out) const {
  for (const auto& m : robot_.modules()) {
    out << "    <exclude body1=\"" << moduleBodyName(m.index) << "\" body2=\"" << moduleHeadName(m.index) << "\"/>\n";
    for (const auto& c : m.connections) {
      if (!c || c->module < m.index) continue;
      for (const auto& a : {moduleBodyName(m.index), moduleHeadName(m.index)})
        for (const auto& b : {moduleBodyName(c->module), moduleHeadName(c->module)})
          out << "    <exclude body1=\"" << a << "\" body2=\"" << b << "\"/>\n";
    }
  }
  for (const auto& bolt : bolts_) {
    const auto& connections = robot_.module(bolt.module).connections;
    if (std::any_of(connections.begin(), connections.end(),
                    [&](const auto& c) { return c && c->module == bolt.other; }))
      continue;  // excluded above
    for (const auto& a : {moduleBodyName(bolt.module), moduleHeadName(bolt.module)})
      for (const auto& b : {moduleBodyName(bolt.other), moduleHeadName(bolt.other)})
        out << "    <exclude body1=\"" << a << "\" body2=\"" << b << "\"/>\n";
  }
}

// Halves with no hinge between them in the kinematic tree move as one rigid piece (MuJoCo's
// weld group); MuJoCo's broad phase never pairs them, and neither do the listed pairs.
int ContactSections::rigidGroup(int module, geo::Half half) const {
  const TreeNode& node = tree_[static_cast<size_t>(module)];
  const geo::Half outer = node.parent < 0 ? geo::Half::Body : geo::halfOf(node.ownConnector);
  if (half != outer || node.parent < 0) return 2 * module + (half == geo::Half::Head ? 1 : 0);
  return rigidGroup(node.parent, geo::halfOf(node.parentConnector));
}

Vec3 ContactSections::boxCentre(int module, geo::Half half) const {
  return world_[static_cast<size_t>(module)].apply({0, (half == geo::Half::Body ? -1 : 1) * module_.length / 4, 0});
}

// Two halves whose rigid pieces are joined by a single hinge (the two pieces of one module) move
// relative to each other only by that hinge's rotation within its range. They can never touch
// when the centre of one stays farther from the other's centre than both boxes' circumradii over
// the whole swing (sampled every 0.1°, with room for the sampling error).
bool ContactSections::neverMeetAcrossOneHinge(int a, geo::Half ha, int b, geo::Half hb) const {
  const int ga = rigidGroup(a, ha), gb = rigidGroup(b, hb);
  for (const auto& m : robot_.modules()) {
    const int outer = rigidGroup(m.index, geo::Half::Body), inner = rigidGroup(m.index, geo::Half::Head);
    if (!((ga == outer && gb == inner) || (ga == inner && gb == outer))) continue;
    const Frame& hinge = world_[static_cast<size_t>(m.index)];
    const Vec3 axis = rotate(hinge.rotation, {1, 0, 0});
    const Vec3 fixed = boxCentre(a, ha), moving = boxCentre(b, hb);
    Vec3 arm{};
    for (size_t k = 0; k < 3; ++k) arm[k] = moving[k] - hinge.position[k];
    const double radius = std::sqrt(module_.width * module_.width / 4 + module_.length * module_.length / 16 +
                                    module_.height * module_.height / 4);
    constexpr double kSampling = 0.002;  // m: sampling error (arm < 1 m at 0.1°) plus slack
    const double range = module_.jointRangeDeg * std::numbers::pi / 180.0;
    for (int i = 0; i <= 1800; ++i) {
      const double angle = -range + 2 * range * i / 1800.0;
      // Rodrigues' rotation of the arm about the axis.
      const double c = std::cos(angle), sn = std::sin(angle);
      const double along = axis[0] * arm[0] + axis[1] * arm[1] + axis[2] * arm[2];
      const Vec3 cross{axis[1] * arm[2] - axis[2] * arm[1], axis[2] * arm[0] - axis[0] * arm[2],
                       axis[0] * arm[1] - axis[1] * arm[0]};
      double distance2 = 0;
      for (size_t k = 0; k < 3; ++k) {
        const double p = hinge.position[k] + arm[k] * c + cross[k] * sn + axis[k] * along * (1 - c);
        distance2 += (p - fixed[k]) * (p - fixed[k]);
      }
      if (std::sqrt(distance2) <= 2 * radius + kSampling) return false;
    }
    return true;
  }
  return false;
}

// Every pair that may touch, so MuJoCo needs no broad phase: each box with the floor, and each
// box with every box of a module that is neither itself nor bolted to it, unless the two move as
// one rigid piece or can never meet.
void ContactSections::emitPairs(std::ostringstream& out, const std::vector<std::string>& groundGeoms,
                                const std::string& groundFriction) const {
  for (const std::string& ground : groundGeoms)
    for (const auto& m : robot_.modules())
      for (const auto& g : {moduleBodyName(m.index), moduleHeadName(m.index)})
        out << "    <pair geom1=\"" << ground << "\" geom2=\"" << g << "\"" << groundFriction << "/>\n";
  for (const auto& m : robot_.modules())
    for (int other = m.index + 1; other < robot_.moduleCount(); ++other) {
      if (bolted(m, other)) continue;
      for (const geo::Half a : {geo::Half::Body, geo::Half::Head})
        for (const geo::Half b : {geo::Half::Body, geo::Half::Head}) {
          if (rigidGroup(m.index, a) == rigidGroup(other, b) || neverMeetAcrossOneHinge(m.index, a, other, b)) continue;
          out << "    <pair geom1=\"" << (a == geo::Half::Body ? moduleBodyName(m.index) : moduleHeadName(m.index))
              << "\" geom2=\"" << (b == geo::Half::Body ? moduleBodyName(other) : moduleHeadName(other)) << "\"/>\n";
        }
    }
}

}  // namespace hormodular::mjcf
