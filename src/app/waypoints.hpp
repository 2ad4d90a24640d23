// SPDX-License-Identifier: GPL-3.0-or-later
// A route of waypoints (simulate --waypoints FILE, docs/tasks.md): the file, and when the robot's
// centre came within the radius of each, in order.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hormodular::app {

inline constexpr double kDefaultWaypointRadius = 0.15;  // m
inline constexpr std::size_t kMostWaypoints = 10000;

struct Waypoint {
  double x = 0, y = 0;  // m, world
  bool operator==(const Waypoint&) const = default;
};

// Throws Error naming `what` ("--waypoints", "waypoints") for an empty route, one of more than
// kMostWaypoints, or a coordinate that is not finite or beyond ±10 km ("waypoints[2] x: …").
void checkRoute(const std::vector<Waypoint>& route, const std::string& what);

// One "x y" per line (metres; "#" starts a comment); throws Error naming the file and line for a
// blank line, a number that is not finite or beyond ±10 km, a line that is not two numbers, no
// waypoint, or more than kMostWaypoints.
std::vector<Waypoint> readWaypoints(const std::filesystem::path& file);

struct WaypointVisit {
  Waypoint at;
  std::optional<double> reachedAt;  // s: when the centre first came within the radius, after the one before
  double closest = 0;               // m: the nearest the centre came (while it was the next one)
  double closestAt = 0;             // s
};

// Follows the centre along the route: waypoint k counts once k − 1 is reached.
class WaypointTracker {
 public:
  WaypointTracker(std::vector<Waypoint> route, double radius);
  void observe(double time, const std::array<double, 3>& centre);
  const std::vector<WaypointVisit>& visits() const { return visits_; }
  std::size_t reached() const { return next_; }
  double radius() const { return radius_; }

 private:
  std::vector<WaypointVisit> visits_;
  double radius_;
  std::size_t next_ = 0;
};

}  // namespace hormodular::app
