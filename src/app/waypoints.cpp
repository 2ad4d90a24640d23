// SPDX-License-Identifier: GPL-3.0-or-later
#include "app/waypoints.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "hormodular/error.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular::app {

namespace {
// A waypoint's coordinate, m: the floor of any terrain is far smaller.
const NumberRule kCoordinate = NumberRule::between(-1e4, 1e4, " m");
}  // namespace

void checkRoute(const std::vector<Waypoint>& route, const std::string& what) {
  if (route.empty()) throw Error(what + ": an empty route");
  if (route.size() > kMostWaypoints) throw Error(what + ": more than " + std::to_string(kMostWaypoints) + " waypoints");
  for (std::size_t k = 0; k < route.size(); ++k) {
    const std::string where = what + "[" + std::to_string(k) + "]";
    checkNumber(route[k].x, kCoordinate, {}, where + " x");
    checkNumber(route[k].y, kCoordinate, {}, where + " y");
  }
}

std::vector<Waypoint> readWaypoints(const std::filesystem::path& file) {
  std::istringstream text(readTextFile(file));
  std::vector<Waypoint> route;
  int lineNumber = 0;
  for (std::string line; std::getline(text, line);) {
    ++lineNumber;
    const SourceLocation where{file.string(), lineNumber};
    const std::string content = line.substr(0, line.find('#'));
    std::istringstream fields(content);
    std::vector<std::string> numbers;
    for (std::string field; fields >> field;) numbers.push_back(field);
    if (numbers.empty()) {
      if (content.size() == line.size()) throw Error(where, "a blank line: one waypoint \"x y\" (metres) per line");
      continue;  // a comment
    }
    if (numbers.size() != 2)
      throw Error(where, "expected two numbers, x y (metres), got " + std::to_string(numbers.size()));
    if (route.size() == kMostWaypoints)
      throw Error(where, "more than " + std::to_string(kMostWaypoints) + " waypoints");
    route.push_back({readNumber(numbers[0], kCoordinate, where, "x"), readNumber(numbers[1], kCoordinate, where, "y")});
  }
  if (route.empty()) throw Error({file.string(), 0}, "holds no waypoint (one \"x y\" in metres per line)");
  return route;
}

WaypointTracker::WaypointTracker(std::vector<Waypoint> route, double radius) : radius_(radius) {
  for (const Waypoint& w : route) visits_.push_back({w, std::nullopt, std::numeric_limits<double>::infinity(), 0});
}

void WaypointTracker::observe(double time, const std::array<double, 3>& centre) {
  if (next_ == visits_.size()) return;
  WaypointVisit& v = visits_[next_];
  const double distance = std::hypot(centre[0] - v.at.x, centre[1] - v.at.y);
  if (distance < v.closest) {
    v.closest = distance;
    v.closestAt = time;
  }
  if (distance <= radius_) {
    v.reachedAt = time;
    ++next_;
  }
}

}  // namespace hormodular::app
