// SPDX-License-Identifier: GPL-3.0-or-later
// For each shipped robot: simulated seconds per CPU second of our simulation loop (the one
// `hormodular simulate` runs) against a raw mj_step loop on the exported model replaying the same
// controls, and against mujoco-testspeed; plus steps per second and the CLI's peak memory.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <regex>
#include <string>
#include <vector>

#include "hormodular/robot/runner.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "sim/mujoco_internal.hpp"

using namespace hormodular;

namespace {

double cpuNow() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string capture(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return out;
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  ::pclose(pipe);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path source = HORMODULAR_SOURCE_DIR;
  const double seconds = argc > 1 ? std::stod(argv[1]) : 30.0;
  const SimulationSettings settings;
  std::printf("simulation benchmark: %.0f simulated s per run, dt = %.2f ms, one thread\n\n", seconds,
              settings.timestep * 1000);
  std::printf("%-18s %10s %10s %10s %8s %12s %10s %9s\n", "robot", "loop s/s", "CLI s/s", "raw s/s", "ratio",
              "testspeed s/s", "steps/s", "CLI MiB");
  for (const char* name : {"kusanagi-2", "multidof-7-tripod", "multidof-9-quad", "multidof-11-2"}) {
    const auto robotFile = source / "robots" / (std::string(name) + ".xml");
    auto gait = source / "gaits/thesis" / (std::string(name) + ".genotype");
    if (!std::filesystem::exists(gait)) gait = source / "gaits" / (std::string(name) + ".genotype");
    const auto robot = loadRobotFile(robotFile).robot;
    const Genotype genotype = readGenotype(gait, robot->moduleCount(), nullptr);
    const auto model = MujocoModel::build(robot, settings);
    const long steps = static_cast<long>(seconds / settings.timestep);

    // Record the controls of one run so the raw loop does exactly the same physics.
    std::vector<double> controls;
    {
      MujocoSimulation sim(model);
      OpenLoopController controller(genotype);
      std::vector<double> targets(static_cast<size_t>(robot->moduleCount()));
      const int nu = model->model()->nu;
      for (long k = 0; k < steps; ++k) {
        controller.jointTargets(ControlTick{k, static_cast<double>(k) * settings.timestep, settings.timestep},
                                RobotSensors{}, targets);
        sim.setJointTargets(targets);
        sim.step(1);
        controls.insert(controls.end(), sim.data()->ctrl, sim.data()->ctrl + nu);
      }
    }

    // Ours: the same loop `hormodular simulate` runs.
    double ours = 0;
    {
      MujocoSimulation sim(model);
      OpenLoopController controller(genotype);
      RunOptions options;
      options.duration = seconds;
      const double t0 = cpuNow();
      runController(sim, controller, options);
      ours = seconds / (cpuNow() - t0);
    }

    // Raw mj_step on the exported model, replaying the recorded controls.
    double raw = 0;
    {
      mjModel* m = compileMjcf(model->mjcf(), name);
      mjData* d = mj_makeData(m);
      const int nu = m->nu;
      const double t0 = cpuNow();
      for (long k = 0; k < steps; ++k) {
        std::copy_n(controls.data() + k * nu, nu, d->ctrl);
        mj_step(m, d);
      }
      raw = seconds / (cpuNow() - t0);
      mj_deleteData(d);
      mj_deleteModel(m);
    }

    // mujoco-testspeed on the exported model (no control: the robot lies still, so its contacts differ).
    double testspeed = 0;
    const auto exported = std::filesystem::temp_directory_path() / ("hormodular-bench-" + std::string(name) + ".xml");
    capture(std::string(HORMODULAR_BINARY) + " export-mjcf " + robotFile.string() + " -o " + exported.string() +
            " 2>&1");
    const std::string out =
        capture("mujoco-testspeed " + exported.string() + " " + std::to_string(steps) + " 1 0 0 2>&1");
    std::smatch match;
    if (std::regex_search(out, match, std::regex("Realtime factor\\s*:\\s*([0-9.]+)"))) testspeed = std::stod(match[1]);
    std::filesystem::remove(exported);

    // The CLI's own figures: its loop speed and its peak memory (VmHWM).
    const std::string cli =
        capture(std::string(HORMODULAR_BINARY) + " simulate " + robotFile.string() + " --open-loop --params " +
                gait.string() + " --time " + std::to_string(seconds) + " --json 2>/dev/null");
    double peak = 0, cliRate = 0;
    if (std::regex_search(cli, match, std::regex("\"peak_memory_mib\": ([0-9.]+)"))) peak = std::stod(match[1]);
    if (std::regex_search(cli, match, std::regex("\"sim_seconds_per_cpu_second\": ([0-9.]+)")))
      cliRate = std::stod(match[1]);
    std::printf("%-18s %10.0f %10.0f %10.0f %8.3f %12.0f %10.0f %9.1f\n", name, ours, cliRate, raw, ours / raw,
                testspeed, ours / settings.timestep, peak);
  }
  std::printf(
      "\ns/s = simulated seconds per CPU second. loop: our simulation loop in this process; CLI: what\n"
      "`hormodular simulate` reports; raw: mj_step on the exported model replaying the same controls.\n"
      "ratio = loop / raw (target >= 0.95). mujoco-testspeed runs without control, so the robot lies still\n"
      "and makes several times more contacts than while walking: not the same work.\n");
  return 0;
}
