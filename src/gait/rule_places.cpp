// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/gait/rule_places.hpp"

#include <algorithm>
#include <queue>
#include <string>

#include "hormodular/error.hpp"

namespace hormodular {

namespace {

// Edges from `from` to every module.
std::vector<int> distancesFrom(const RobotDescription& robot, int from) {
  std::vector<int> distance(static_cast<size_t>(robot.moduleCount()), -1);
  std::queue<int> next;
  distance[static_cast<size_t>(from)] = 0;
  next.push(from);
  while (!next.empty()) {
    const int m = next.front();
    next.pop();
    for (const auto& c : robot.module(m).connections)
      if (c && distance[static_cast<size_t>(c->module)] < 0) {
        distance[static_cast<size_t>(c->module)] = distance[static_cast<size_t>(m)] + 1;
        next.push(c->module);
      }
  }
  return distance;
}

}  // namespace

std::vector<int> treeCentres(const RobotDescription& robot) {
  std::vector<int> eccentricity;
  for (int m = 0; m < robot.moduleCount(); ++m) {
    const auto distance = distancesFrom(robot, m);
    eccentricity.push_back(*std::max_element(distance.begin(), distance.end()));
  }
  std::vector<int> centres;
  const int least = *std::min_element(eccentricity.begin(), eccentricity.end());
  for (int m = 0; m < robot.moduleCount(); ++m)
    if (eccentricity[static_cast<size_t>(m)] == least) centres.push_back(m);
  return centres;
}

std::vector<RulePlace> rulePlacesOf(const RobotDescription& robot, int root) {
  const int n = robot.moduleCount();
  if (root < 0 || root >= n)
    throw Error("rule places: the root " + std::to_string(root) + " is not a module of " + robot.name() + " (0 to " +
                std::to_string(n - 1) + ")");
  const auto at = [](int m) { return static_cast<size_t>(m); };
  // Breadth first from the root: every module after its parent.
  std::vector<int> order{root}, parent(at(n), -1);
  std::vector<bool> seen(at(n), false);
  seen[at(root)] = true;
  for (size_t i = 0; i < order.size(); ++i)
    for (const auto& c : robot.module(order[i]).connections)
      if (c && !seen[at(c->module)]) {
        seen[at(c->module)] = true;
        parent[at(c->module)] = order[i];
        order.push_back(c->module);
      }
  std::vector<RulePlace> places(at(n));
  for (int m = 0; m < n; ++m) {
    RulePlace& place = places[at(m)];
    const ModuleDescription& module = robot.module(m);
    place.root = m == root;
    place.children = module.usedConnectors() - (place.root ? 0 : 1);
    place.orientation = module.orientation;
    for (Connector own : kAllConnectors)
      if (const auto& c = module.at(own); c && c->module == parent[at(m)]) {
        place.ownConnector = own;
        place.parentConnector = c->remote;
        place.rotation = c->rotation;
      }
  }
  // Subtree heights from the leaves in; then each child's rest height from its parent's and its
  // siblings' subtrees.
  for (auto m = order.rbegin(); m != order.rend(); ++m)
    if (const int p = parent[at(*m)]; p >= 0)
      places[at(p)].subtreeHeight = std::max(places[at(p)].subtreeHeight, places[at(*m)].subtreeHeight + 1);
  for (const int m : order)
    for (const auto& c : robot.module(m).connections) {
      if (!c || c->module == parent[at(m)]) continue;
      int rest = places[at(m)].restHeight;
      for (const auto& sibling : robot.module(m).connections)
        if (sibling && sibling->module != c->module && sibling->module != parent[at(m)])
          rest = std::max(rest, places[at(sibling->module)].subtreeHeight + 1);
      places[at(c->module)].restHeight = rest + 1;
    }
  return places;
}

}  // namespace hormodular
