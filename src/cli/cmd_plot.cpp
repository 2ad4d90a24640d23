// SPDX-License-Identifier: GPL-3.0-or-later
#include <filesystem>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/number_option.hpp"
#include "hormodular/viz/plots.hpp"

namespace hormodular::cli {

void registerPlotCommand(CLI::App& app) {
  auto* sub =
      app.add_subcommand("plot", "Plot a trajectory (path, joint angles) or an evolution run (fitness) with gnuplot");
  sub->footer(
      "  hormodular plot trajectory.csv -o plots/     path.png, joints.png\n"
      "  hormodular plot runs/tripod -o plots/        fitness.png");
  struct Args {
    std::string input, output;
    std::string format = "png";
  };
  auto args = std::make_shared<Args>();
  sub->add_option("input", args->input, "Trajectory CSV (simulate --trajectory) or evolution run folder")
      ->required()
      ->check(existingPath());
  sub->add_option("-o,--output", args->output, "Folder for the plots")->required();
  sub->add_option("--format", args->format, "png (default) or svg")->check(oneOf({"png", "svg"}));
  sub->callback([args] {
    const PlotFormat format = args->format == "svg" ? PlotFormat::Svg : PlotFormat::Png;
    std::vector<std::filesystem::path> written;
    if (std::filesystem::is_directory(args->input))
      written.push_back(plotFitness(args->input, args->output, format));
    else
      written = plotTrajectory(args->input, args->output, format);
    for (const auto& f : written) std::cout << "wrote " << f.string() << "\n";
  });
}

}  // namespace hormodular::cli
