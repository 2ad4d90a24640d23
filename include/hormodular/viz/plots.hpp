// SPDX-License-Identifier: GPL-3.0-or-later
// Plots through gnuplot (PNG and SVG): the robot's path (thesis Fig. 7.3), joint angles over time,
// and the evolution curve (thesis Fig. 7.1).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace hormodular {

enum class PlotFormat { Png, Svg };

// A route's waypoint on a path plot (m, world) and the radius it is reached within.
struct RoutePoint {
  double x = 0, y = 0;
};
// From a trajectory CSV (`simulate --trajectory`): path.<ext> and joints.<ext>, the path with the
// route's waypoints (numbered, each in a circle of `radius` m) when given. Returns the files.
std::vector<std::filesystem::path> plotTrajectory(const std::filesystem::path& csv, const std::filesystem::path& outDir,
                                                  PlotFormat format, const std::vector<RoutePoint>& route = {},
                                                  double radius = 0.15);
// From an evolution run folder (its log.csv): fitness.<ext>.
std::filesystem::path plotFitness(const std::filesystem::path& runFolder, const std::filesystem::path& outDir,
                                  PlotFormat format);

// Lines with a shaded band around each (a study's median and quartiles over evaluations).
struct BandCurve {
  std::string title;
  std::vector<double> x, middle, low, high;
};
std::filesystem::path plotBands(const std::vector<BandCurve>& curves, const std::string& title,
                                const std::string& xLabel, const std::string& yLabel,
                                const std::filesystem::path& output);
// One box per sample — the quartiles and the median as given (so that a plot shows the numbers of
// its table, whatever quantile rule made them), whiskers to the extremes — and its points.
struct BoxSample {
  std::string title;
  std::vector<double> values;
  double min = 0, q1 = 0, median = 0, q3 = 0, max = 0;
};
std::filesystem::path plotBoxes(const std::vector<BoxSample>& samples, const std::string& title,
                                const std::string& yLabel, const std::filesystem::path& output);

// A map of whole-numbered cells coloured by value (MAP-Elites' archive): empty cells stay white, each
// filled one shows its value.
struct HeatCell {
  int x = 0, y = 0;
  double value = 0;
};
std::filesystem::path plotHeatmap(const std::vector<HeatCell>& cells, std::pair<int, int> xRange,
                                  std::pair<int, int> yRange, const std::string& title, const std::string& xLabel,
                                  const std::string& yLabel, const std::string& valueLabel,
                                  const std::filesystem::path& output);

// A Pareto front of two objectives (evolve --objectives): the front's members joined and numbered
// as front.csv numbers them, over the last population's points.
struct FrontPoint {
  double x = 0, y = 0;
};
std::filesystem::path plotFront(const std::vector<FrontPoint>& front, const std::vector<FrontPoint>& population,
                                const std::string& title, const std::string& xLabel, const std::string& yLabel,
                                const std::filesystem::path& output);

}  // namespace hormodular
