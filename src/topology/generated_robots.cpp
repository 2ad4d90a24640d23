// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/topology/generated_robots.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "hormodular/topology/module_geometry.hpp"
#include "hormodular/topology/placement.hpp"

namespace hormodular {

namespace {

namespace geo = module_geometry;

// The orientation (multiples of 90°) whose rotation is `r`; every quarter-turn rotation has one.
Orientation orientationOf(const Rotation& r) {
  for (int roll : {0, 90, 180, -90})
    for (int pitch : {0, 90, 180, -90})
      for (int yaw : {0, 90, 180, -90}) {
        const Orientation o{roll, pitch, yaw};
        if (o.rotation() == r) return o;
      }
  throw Error("internal: a rotation without an orientation");
}

struct Box {
  Vec3 low, high;
};

// The module's outline (joint at 0), shrunk a little so that bolted neighbours, which touch face to
// face, do not count as overlapping.
Box outline(const Frame& frame) {
  constexpr double kSlack = 0.002;
  const Vec3 half = rotate(frame.rotation, {geo::kWidth / 2, geo::kLength / 2, geo::kHeight / 2});
  Box box;
  for (size_t k = 0; k < 3; ++k) {
    const double extent = std::abs(half[k]) - kSlack;
    box.low[k] = frame.position[k] - extent;
    box.high[k] = frame.position[k] + extent;
  }
  return box;
}

bool overlap(const Box& a, const Box& b) {
  for (size_t k = 0; k < 3; ++k)
    if (a.high[k] <= b.low[k] || b.high[k] <= a.low[k]) return false;
  return true;
}

// SplitMix64: a small generator whose output is the same on every platform (std's distributions are
// not).
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }

 private:
  std::uint64_t state_;
};

class Builder {
 public:
  explicit Builder(std::string name) {
    draft_.name = std::move(name);
    draft_.sourceFile = "<" + draft_.name + ">";
  }

  void addRoot() { add(Frame{}); }

  // Bolts a new module to `parent`; false (and nothing added) when it would overlap a module.
  bool tryAttach(int parent, Connector parentConnector, Connector ownConnector, int rotation) {
    const Frame frame =
        frames_[static_cast<size_t>(parent)] * matedFrame(parentConnector, ownConnector, rotation);
    const Box box = outline(frame);
    if (std::any_of(boxes_.begin(), boxes_.end(),
                    [&](const Box& other) { return overlap(box, other); }))
      return false;
    const int child = add(frame);
    draft_.modules[static_cast<size_t>(parent)].connections.push_back(
        {parentConnector, child, ownConnector, {}, 0});
    draft_.modules[static_cast<size_t>(child)].connections.push_back(
        {ownConnector, parent, parentConnector, {}, 0});
    used_[static_cast<size_t>(parent)][code(parentConnector)] = true;
    used_[static_cast<size_t>(child)][code(ownConnector)] = true;
    return true;
  }

  bool isUsed(int module, Connector c) const { return used_[static_cast<size_t>(module)][code(c)]; }
  int count() const { return static_cast<int>(frames_.size()); }
  RobotPtr finish() const { return RobotDescription::validate(draft_); }

 private:
  int add(const Frame& frame) {
    const int index = count();
    frames_.push_back(frame);
    boxes_.push_back(outline(frame));
    used_.push_back({});
    draft_.modules.push_back({index, orientationOf(frame.rotation), {}, 0});
    return index;
  }

  RobotDraft draft_;
  std::vector<Frame> frames_;
  std::vector<Box> boxes_;
  std::vector<std::array<bool, kConnectorCount>> used_;
};

}  // namespace

RobotPtr makeSnake(int modules) {
  if (modules < 1) throw Error("a snake needs at least one module");
  Builder builder("snake-" + std::to_string(modules));
  builder.addRoot();
  for (int i = 1; i < modules; ++i) builder.tryAttach(i - 1, Connector::Front, Connector::Back, 0);
  return builder.finish();
}

RobotPtr makeRandomTree(int modules, std::uint64_t seed) {
  if (modules < 1) throw Error("a tree needs at least one module");
  Builder builder("tree-" + std::to_string(modules) + "-seed-" + std::to_string(seed));
  builder.addRoot();
  Random random(seed);
  long attempts = 0;
  while (builder.count() < modules) {
    if (++attempts > 1000L * modules)
      throw Error("no room to place " + std::to_string(modules) + " modules");
    const int parent = random.below(builder.count());
    const Connector parentConnector =
        kAllConnectors[static_cast<size_t>(random.below(kConnectorCount))];
    if (builder.isUsed(parent, parentConnector)) continue;
    const Connector ownConnector =
        kAllConnectors[static_cast<size_t>(random.below(kConnectorCount))];
    builder.tryAttach(parent, parentConnector, ownConnector, random.below(kRotationCount));
  }
  return builder.finish();
}

}  // namespace hormodular
