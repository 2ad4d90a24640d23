// SPDX-License-Identifier: GPL-3.0-or-later
#include "topology/placement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <vector>

#include "hormodular/topology/module_geometry.hpp"

namespace hormodular {

Vec3 rotate(const Rotation& r, const Vec3& v) {
  Vec3 out{};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      out[static_cast<size_t>(i)] += r.m[static_cast<size_t>(i)][static_cast<size_t>(k)] * v[static_cast<size_t>(k)];
  return out;
}

Vec3 Frame::apply(const Vec3& local) const {
  const Vec3 turned = rotate(rotation, local);
  return {position[0] + turned[0], position[1] + turned[1], position[2] + turned[2]};
}

Frame Frame::operator*(const Frame& inner) const {
  return {rotation * inner.rotation, apply(inner.position)};
}

Frame matedFrame(const ModuleShape& module, Connector parentConnector, Connector ownConnector, int rotation) {
  Frame frame;
  frame.rotation = matingRotation(parentConnector, ownConnector, rotation);
  const Vec3 own = rotate(frame.rotation, module.connectorFaceCentre(ownConnector));
  const Vec3 face = module.connectorFaceCentre(parentConnector);
  frame.position = {face[0] - own[0], face[1] - own[1], face[2] - own[2]};
  return frame;
}

double restOverlapDepth(const ModuleShape& module, const Frame& a, const Frame& b) {
  const Vec3 half{module.width / 2, module.length / 2, module.height / 2};
  double depth = std::numeric_limits<double>::infinity();
  for (size_t axis = 0; axis < 3; ++axis) {
    double extentA = 0, extentB = 0;
    for (size_t k = 0; k < 3; ++k) {
      extentA += std::abs(a.rotation.m[axis][k]) * half[k];
      extentB += std::abs(b.rotation.m[axis][k]) * half[k];
    }
    depth = std::min(depth, extentA + extentB - std::abs(a.position[axis] - b.position[axis]));
  }
  return depth;
}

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

}  // namespace hormodular
