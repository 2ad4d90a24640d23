// SPDX-License-Identifier: GPL-3.0-or-later
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/sim_options.hpp"
#include "hormodular/files.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/sim/mujoco_backend.hpp"

namespace hormodular::cli {

namespace {

struct SimulateArgs {
  std::string robot;
  bool openLoop = false;
  std::string params;
  double time = 30.0;
  std::optional<double> controlPeriod;
  std::string trajectory;
  double samplePeriod = 0.01;
  bool json = false;
  SimulationCli sim;
};

class TrajectoryCsv {
 public:
  explicit TrajectoryCsv(int joints) {
    out_ << "time_s,x_m,y_m,z_m";
    for (int j = 0; j < joints; ++j) out_ << ",joint" << j << "_deg";
    out_ << "\n";
  }
  void add(double t, const MujocoSimulation& sim) {
    const auto c = sim.centre();
    out_ << formatNumber(t) << ',' << formatNumber(c[0]) << ',' << formatNumber(c[1]) << ',' << formatNumber(c[2]);
    for (double a : sim.jointAngles()) out_ << ',' << formatNumber(a);
    out_ << "\n";
  }
  std::string text() const { return out_.str(); }

 private:
  std::ostringstream out_;
};

void simulate(const SimulateArgs& args) {
  const LoadedRobot loaded = loadRobotFile(args.robot);
  printDiagnostics(loaded.notes);
  const SimulationSettings settings = args.sim.resolve();
  if (!(args.time > 0)) throw Error("--time must be positive, got " + formatNumber(args.time));
  if (!args.openLoop) throw Error("the hormone controller is not available yet: use --open-loop --params GENOTYPE");
  if (args.params.empty()) throw Error("--open-loop needs --params GENOTYPE (one \"A O Phi\" line per module, then f)");
  Diagnostics notes;
  const Genotype genotype = readGenotype(args.params, loaded.robot->moduleCount(), &notes);
  printDiagnostics(notes);

  const auto model = MujocoModel::build(loaded.robot, settings);
  MujocoSimulation simulation(model);
  OpenLoopController controller(genotype);

  RunOptions options;
  options.duration = args.time;
  options.controlPeriod = args.controlPeriod.value_or(settings.timestep);
  std::optional<TrajectoryCsv> trajectory;
  if (!args.trajectory.empty()) {
    trajectory.emplace(simulation.jointCount());
    options.samplePeriod = args.samplePeriod;
    options.sample = [&](double t, const RobotBackend&) { trajectory->add(t, simulation); };
  }
  const Stopwatch clock;
  const RunResult result = runController(simulation, controller, options);
  const double wall = clock.wallSeconds(), cpu = clock.cpuSeconds();
  if (trajectory) writeFileAtomically(args.trajectory, trajectory->text());

  const double distance = result.distance.value_or(0);
  const double speedCm = 100.0 * result.speed.value_or(0);
  if (args.json) {
    nlohmann::ordered_json j;
    j["robot"] = loaded.robot->name();
    j["controller"] = "open-loop";
    j["distance_m"] = distance;
    j["speed_cm_s"] = speedCm;
    j["sim_time_s"] = result.simulatedTime;
    j["steps"] = simulation.stepCount();
    j["dt_s"] = settings.timestep;
    j["control_period_s"] = options.controlPeriod;
    j["wall_time_s"] = wall;
    j["cpu_time_s"] = cpu;
    j["sim_seconds_per_cpu_second"] = cpu > 0 ? result.simulatedTime / cpu : 0.0;
    j["peak_memory_mib"] = peakMemoryMiB();
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << std::fixed << loaded.robot->name() << ", open-loop gait from " << args.params << "\n"
            << "  distance     " << std::setprecision(4) << distance << " m\n"
            << "  speed        " << std::setprecision(3) << speedCm << " cm/s\n"
            << "  simulated    " << std::setprecision(3) << result.simulatedTime << " s in " << simulation.stepCount()
            << " steps of " << std::setprecision(2) << settings.timestep * 1000 << " ms\n"
            << "  wall / CPU   " << std::setprecision(3) << wall << " s / " << cpu << " s  ("
            << std::setprecision(0) << (cpu > 0 ? result.simulatedTime / cpu : 0.0) << " simulated s per CPU s)\n";
  if (trajectory) std::cout << "  trajectory   " << args.trajectory << "\n";
}

}  // namespace

void registerSimulateCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("simulate", "Simulate the robot walking in MuJoCo and report distance and speed");
  auto args = std::make_shared<SimulateArgs>();
  sub->add_option("robot", args->robot, "Robot file (XML)")->required();
  sub->add_flag("--open-loop", args->openLoop, "Drive each module's oscillator from --params by module index");
  sub->add_option("--params", args->params, "Genotype file: one \"A O Phi\" line per module, then f")
      ->check(CLI::ExistingFile);
  sub->add_option("--time", args->time, "Simulated seconds (default 30)");
  sub->add_option("--control-period", args->controlPeriod, "t_step: oscillator update period, s (default: --dt)");
  sub->add_option("--trajectory", args->trajectory, "Write a CSV: time, centre x y z, every joint angle");
  sub->add_option("--sample-period", args->samplePeriod, "Trajectory sample period, s (default 0.01)");
  sub->add_flag("--json", args->json, "Print one JSON object");
  args->sim.addTo(sub);
  sub->callback([args] { simulate(*args); });
}

}  // namespace hormodular::cli
