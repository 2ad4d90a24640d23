// SPDX-License-Identifier: GPL-3.0-or-later
#include <filesystem>
#include <iostream>

#include "app/run_request.hpp"
#include "app/waypoints.hpp"
#include "cli/commands.hpp"
#include "cli/number_option.hpp"
#include "cli/run_options.hpp"
#include "hormodular/viz/plots.hpp"

namespace hormodular::cli {

void registerPlotCommand(CLI::App& app) {
  auto* sub =
      app.add_subcommand("plot", "Plot a trajectory (path, joint angles) or an evolution run (fitness) with gnuplot");
  sub->footer(
      "  hormodular plot trajectory.csv -o plots/     path.png, joints.png\n"
      "  hormodular plot runs/tripod -o plots/        fitness.png");
  struct Args {
    std::string input, output, waypoints;
    std::string format = "png";
    double radius = app::kDefaultWaypointRadius;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("input", args->input, "Trajectory CSV (simulate --trajectory) or evolution run folder")
      ->required()
      ->check(existingPath());
  sub->add_option("-o,--output", args->output, "Folder for the plots")->required();
  sub->add_option("--format", args->format, "png (default) or svg")->check(oneOf({"png", "svg"}));
  sub->add_option("--waypoints", args->waypoints, "A route file (simulate --waypoints): drawn on path.png")
      ->check(existingFile());
  addNumberOption(sub, app::options::waypointRadius(), args->radius);
  sub->callback([args] {
    const PlotFormat format = args->format == "svg" ? PlotFormat::Svg : PlotFormat::Png;
    std::vector<std::filesystem::path> written;
    if (std::filesystem::is_directory(args->input))
      written.push_back(plotFitness(args->input, args->output, format));
    else {
      std::vector<RoutePoint> route;
      if (!args->waypoints.empty())
        for (const auto& w : app::readWaypoints(args->waypoints)) route.push_back({w.x, w.y});
      written = plotTrajectory(args->input, args->output, format, route, args->radius);
    }
    for (const auto& f : written) std::cout << "wrote " << f.string() << "\n";
  });
}

}  // namespace hormodular::cli
