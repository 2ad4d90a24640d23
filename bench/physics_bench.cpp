// SPDX-License-Identifier: GPL-3.0-or-later
// The physics settings side by side, in one run: simulated seconds per CPU second of the round-1
// preset and of the default on every shipped robot (medians of interleaved runs), the speed of
// every shipped gait with both and with the reference (0.25 ms steps, 100 solver iterations), the
// memory of one simulation, and how the cost grows with the robot (generated trees and snakes).
// Usage: bench_physics [seconds] [repeats]
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "gait/travelling_wave.hpp"
#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/robot/runner.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "hormodular/topology/random_robot.hpp"

using namespace hormodular;

namespace {

double cpuNow() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Run {
  double speedCmS = 0;
  double cpuSeconds = 0;
  double dataMiB = 0;  // the simulation's mjData (what each extra evaluation thread adds)
  int contactCapacity = 0;
};

Run simulate(const RobotPtr& robot, const Genotype& gait, const SimulationSettings& settings, double seconds) {
  MujocoSimulation sim(MujocoModel::build(robot, settings));
  OpenLoopController controller(gait);
  RunOptions options;
  options.duration = seconds;
  const double t0 = cpuNow();
  const RunResult result = runController(sim, controller, options);
  Run run;
  run.cpuSeconds = cpuNow() - t0;
  run.speedCmS = 100 * result.speed.value_or(0);
  const mjData* d = sim.data();
  run.dataMiB = static_cast<double>(d->nbuffer + d->nstack * static_cast<long>(sizeof(mjtNum))) / (1024.0 * 1024.0);
  run.contactCapacity = sim.model().capacity().contacts;
  return run;
}

struct ShippedGait {
  std::string robot, gait;
};

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path source = HORMODULAR_SOURCE_DIR;
  const double seconds = argc > 1 ? std::stod(argv[1]) : 30.0;
  const int repeats = argc > 2 ? std::stoi(argv[2]) : 5;
  const SimulationSettings round1 = *physicsPreset("round1");
  const SimulationSettings current = *physicsPreset("default");
  SimulationSettings reference = current;
  reference.timestep = 0.00025;
  reference.solverIterations = 100;

  std::printf(
      "physics benchmark: %.0f simulated s per run, one thread; round1 = dt %.2f ms, %s pairs; "
      "default = dt %.2f ms, "
      "%s pairs; reference = default at dt 0.25 ms, 100 solver iterations\n\n",
      seconds, round1.timestep * 1e3, contactPairsName(round1.contactPairs), current.timestep * 1e3,
      contactPairsName(current.contactPairs));

  const std::vector<ShippedGait> gaits = {
      {"kusanagi-2", "gaits/kusanagi-2.genotype"},
      {"multidof-7-tripod", "gaits/evolved/multidof-7-tripod.genotype"},
      {"multidof-9-quad", "gaits/evolved/multidof-9-quad.genotype"},
      {"multidof-11-2", "gaits/evolved/multidof-11-2.genotype"},
      {"multidof-7-tripod", "gaits/thesis/multidof-7-tripod.genotype"},
      {"multidof-9-quad", "gaits/thesis/multidof-9-quad.genotype"},
      {"multidof-11-2", "gaits/thesis/multidof-11-2.genotype"},
  };

  std::printf("CPU cost, median of %d interleaved runs (s/s = simulated seconds per CPU second)\n", repeats);
  std::printf("%-40s %12s %12s %8s %13s %13s\n", "gait", "round1 s/s", "default s/s", "ratio", "round1 MiB",
              "default MiB");
  double worstRatio = 1e9;
  for (size_t g = 0; g < 4; ++g) {
    const auto robot = loadRobotFile(source / "robots" / (gaits[g].robot + ".xml")).robot;
    const Genotype gait = readGenotype(source / gaits[g].gait, robot->moduleCount(), nullptr);
    std::vector<double> old, now;
    Run oldRun, newRun;
    for (int r = 0; r < repeats; ++r) {
      oldRun = simulate(robot, gait, round1, seconds);
      newRun = simulate(robot, gait, current, seconds);
      old.push_back(seconds / oldRun.cpuSeconds);
      now.push_back(seconds / newRun.cpuSeconds);
    }
    const double ratio = median(now) / median(old);
    worstRatio = std::min(worstRatio, ratio);
    std::printf("%-40s %12.0f %12.0f %7.2fx %13.2f %13.2f\n", gaits[g].gait.c_str(), median(old), median(now), ratio,
                oldRun.dataMiB, newRun.dataMiB);
  }
  std::printf("lowest ratio %.2fx\n\n", worstRatio);

  std::printf("Fidelity: speed of every shipped gait, cm/s\n");
  std::printf("%-40s %11s %11s %11s %10s %10s\n", "gait", "reference", "round1", "default", "round1 %", "default %");
  double worst = 0;
  for (const auto& g : gaits) {
    const auto robot = loadRobotFile(source / "robots" / (g.robot + ".xml")).robot;
    const Genotype gait = readGenotype(source / g.gait, robot->moduleCount(), nullptr);
    const double ref = simulate(robot, gait, reference, seconds).speedCmS;
    const double old = simulate(robot, gait, round1, seconds).speedCmS;
    const double now = simulate(robot, gait, current, seconds).speedCmS;
    const double oldDev = 100 * (old / ref - 1), newDev = 100 * (now / ref - 1);
    if (g.gait.find("thesis/") == std::string::npos) worst = std::max(worst, std::abs(newDev));
    std::printf("%-40s %11.3f %11.3f %11.3f %+9.1f%% %+9.1f%%\n", g.gait.c_str(), ref, old, now, oldDev, newDev);
  }
  std::printf(
      "largest deviation of the default from the reference (evolved gaits and the snake): %.1f "
      "%%\n\n",
      worst);

  std::printf(
      "Scale: generated robots, travelling-wave gait (30 deg, 1 Hz, 60 deg per module), default "
      "settings\n");
  std::printf("%-10s %8s %10s %10s %16s %14s %14s %11s\n", "robot", "modules", "sim_s", "s/s", "module-s/CPU-s",
              "us/module-step", "vs 20 modules", "data MiB");
  for (const char* family : {"tree", "snake"}) {
    double at20 = 0;
    for (int n : {10, 20, 50, 100, 200}) {
      const auto robot = std::string(family) == "tree" ? randomTree(n, 1, cad::defaultModule()) : snake(n);
      const double simSeconds = std::max(1.0, std::min(seconds, 1000.0 / n));
      std::vector<double> cpu;
      Run run;
      for (int r = 0; r < std::max(1, repeats / 2); ++r) {
        run = simulate(robot, travellingWaveGait(n), current, simSeconds);
        cpu.push_back(run.cpuSeconds);
      }
      const double c = median(cpu);
      const double perModuleStep = 1e6 * c / (simSeconds / current.timestep) / n;
      if (n == 20) at20 = perModuleStep;
      std::printf("%-10s %8d %10.1f %10.1f %16.0f %14.2f %14s %11.1f\n", family, n, simSeconds, simSeconds / c,
                  n * simSeconds / c, perModuleStep,
                  at20 > 0 ? (std::to_string(perModuleStep / at20).substr(0, 4) + "x").c_str() : "-", run.dataMiB);
    }
  }
  return 0;
}
