// SPDX-License-Identifier: GPL-3.0-or-later
// `simulate --waypoints FILE` (docs/tasks.md): when the centre reached each waypoint, in order,
// against the run's own trajectory; and every bad route file refused naming its line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli/cli_runner.hpp"
#include "required_tools.hpp"

namespace {

namespace fs = std::filesystem;
using hormodular::testing::CliResult;
using hormodular::testing::quoted;
using hormodular::testing::readAll;
using hormodular::testing::runCli;
using hormodular::testing::TempDir;
using hormodular::testing::writeAll;

const std::string kSource = HORMODULAR_SOURCE_DIR;
const std::string kWalk = "simulate " + kSource + "/robots/multidof-7-tripod.xml --open-loop --params " + kSource +
                          "/gaits/evolved/multidof-7-tripod.genotype --time 4";

TEST(Waypoints, EachIsReachedWhenTheTrajectoryFirstComesWithinTheRadiusAfterTheOneBefore) {
  TempDir dir;
  const fs::path route = dir.path() / "route.txt", trajectory = dir.path() / "t.csv";
  writeAll(route, "# x y, metres\n0.2 -0.1\n0.5 -0.3   # the second\n5 5\n");
  const CliResult r = runCli(kWalk + " --waypoints " + quoted(route.string()) + " --trajectory " +
                             quoted(trajectory.string()) + " --sample-period 0.005 --json");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const auto json = nlohmann::json::parse(r.out.substr(r.out.find('{')))["waypoints"];
  ASSERT_EQ(json["route"].size(), 3u);
  EXPECT_EQ(json["radius_m"].get<double>(), 0.15);
  // The trajectory, sampled every control step: the first time each is within 0.15 m, in order.
  std::istringstream csv(readAll(trajectory));
  std::string line;
  std::getline(csv, line);
  const double points[3][2] = {{0.2, -0.1}, {0.5, -0.3}, {5, 5}};
  std::size_t next = 0;
  std::vector<double> reached;
  while (std::getline(csv, line) && next < 3) {
    std::istringstream fields(line);
    std::string t, x, y;
    std::getline(fields, t, ',');
    std::getline(fields, x, ',');
    std::getline(fields, y, ',');
    if (std::hypot(std::stod(x) - points[next][0], std::stod(y) - points[next][1]) <= 0.15) {
      reached.push_back(std::stod(t));
      ++next;
    }
  }
  ASSERT_GE(reached.size(), 1u) << "the gait walks past the first waypoint";
  EXPECT_EQ(json["reached"].get<std::size_t>(), reached.size());
  for (std::size_t k = 0; k < reached.size(); ++k)
    EXPECT_NEAR(json["route"][k]["reached_s"].get<double>(), reached[k], 1e-9) << k;
  EXPECT_TRUE(json["route"][2]["reached_s"].is_null());  // 7 m away
  EXPECT_GT(json["route"][2]["closest_m"].get<double>(), 5);
  // The report says the same in words; a wider radius reaches earlier.
  const CliResult text = runCli(kWalk + " --waypoints " + quoted(route.string()));
  EXPECT_NE(text.out.find("  waypoints    " + std::to_string(reached.size()) + " of 3 reached within 0.15 m"),
            std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("not reached: closest"), std::string::npos) << text.out;
  const CliResult wide = runCli(kWalk + " --waypoints " + quoted(route.string()) + " --waypoint-radius 0.3 --json");
  const auto wider = nlohmann::json::parse(wide.out.substr(wide.out.find('{')))["waypoints"];
  EXPECT_LT(wider["route"][0]["reached_s"].get<double>(), reached[0]);
}

TEST(Waypoints, PlotDrawsTheRouteOnThePathAndRefusesABadRouteWritingNothing) {
  if (!hormodular::testing::onPath("gnuplot"))
    SKIP_UNLESS_REQUIRED("gnuplot is not installed (./run deps installs gnuplot-nox): no plots to check");
  TempDir dir;
  const fs::path route = dir.path() / "route.txt", trajectory = dir.path() / "t.csv";
  writeAll(route, "0.2 -0.1\n0.5 -0.3\n1 1\n");
  ASSERT_EQ(runCli(kWalk + " --trajectory " + quoted(trajectory.string())).exitCode, 0);
  const CliResult plain = runCli("plot " + quoted(trajectory.string()) + " -o " + quoted((dir.path() / "a").string()));
  ASSERT_EQ(plain.exitCode, 0) << plain.out;
  const CliResult drawn = runCli("plot " + quoted(trajectory.string()) + " -o " + quoted((dir.path() / "b").string()) +
                                 " --waypoints " + quoted(route.string()) + " --waypoint-radius 0.2");
  ASSERT_EQ(drawn.exitCode, 0) << drawn.out;
  EXPECT_EQ(drawn.out.find("warning"), std::string::npos) << drawn.out;  // gnuplot read every waypoint
  EXPECT_NE(readAll(dir.path() / "a/path.png"), readAll(dir.path() / "b/path.png"));
  EXPECT_EQ(readAll(dir.path() / "a/joints.png"), readAll(dir.path() / "b/joints.png"));
  writeAll(route, "0.2\n");
  const CliResult bad = runCli("plot " + quoted(trajectory.string()) + " -o " + quoted((dir.path() / "c").string()) +
                               " --waypoints " + quoted(route.string()));
  EXPECT_EQ(bad.exitCode, 1) << bad.out;
  EXPECT_NE(bad.out.find("route.txt:1: expected two numbers"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(dir.path() / "c"));
}

TEST(Waypoints, ABadRouteFileIsRefusedNamingItsLine) {
  TempDir dir;
  std::string million;
  for (int i = 0; i < 10001; ++i) million += std::to_string(i) + " 0\n";
  const std::pair<std::string, std::string> cases[] = {
      {"0 0\n\n1 1\n", "route.txt:2: a blank line"},
      {"0 0\n1\n", "route.txt:2: expected two numbers, x y (metres), got 1"},
      {"0 0 0\n", "route.txt:1: expected two numbers, x y (metres), got 3"},
      {"nan 1\n", "route.txt:1: x: nan is not a finite number"},
      {"1 inf\n", "route.txt:1: y: inf is not a finite number"},
      {"1e300 1\n", "route.txt:1: x: 1e300 is out of range"},
      {"one two\n", "route.txt:1: x: "},
      {"# only a comment\n", "route.txt: holds no waypoint"},
      {"", "route.txt: holds no waypoint"},
      {million, "route.txt:10001: more than 10000 waypoints"},
  };
  for (const auto& [text, message] : cases) {
    writeAll(dir.path() / "route.txt", text);
    const CliResult r = runCli(kWalk + " --waypoints " + quoted((dir.path() / "route.txt").string()));
    EXPECT_EQ(r.exitCode, 1) << message << ": " << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << r.out;
  }
  const CliResult missing = runCli(kWalk + " --waypoints /no/such/route.txt");
  EXPECT_EQ(missing.exitCode, 1) << missing.out;
  EXPECT_NE(missing.out.find("/no/such/route.txt"), std::string::npos) << missing.out;
}

}  // namespace
