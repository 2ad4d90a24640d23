// SPDX-License-Identifier: GPL-3.0-or-later
// The evaluations of `hormodular evolve` (pagmo's batch evaluator over the gait problem, tree
// protocol keys) on a seeded random batch: prints evaluations per second and writes the batch as
// open-loop genotypes by module index, with their speeds, so that bench/python-evaluate.sh can time
// hormodular.evaluate() on the very same gaits and check it gets the same speeds.
// usage: bench_evaluate ROBOT.xml BATCH EVAL_TIME WORKERS OUT.txt
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"

using namespace hormodular;

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: bench_evaluate ROBOT.xml BATCH EVAL_TIME WORKERS OUT.txt\n");
    return 2;
  }
  try {
    const std::string robot = argv[1];
    const auto batch = static_cast<size_t>(readNumber(argv[2], NumberRule::wholeBetween(1, 1e6), {}, "BATCH"));
    const double evalTime = readNumber(argv[3], NumberRule::positive(3600), {}, "EVAL_TIME");
    const auto workers = static_cast<unsigned>(readNumber(argv[4], NumberRule::wholeBetween(1, 1024), {}, "WORKERS"));
    const GaitProblem gait(readTextFile(robot), robot, SimulationSettings{}, GenotypeBounds{}, evalTime,
                           Protocol::tree());
    const pagmo::problem problem(gait);
    const auto [low, high] = problem.get_bounds();
    std::mt19937_64 random(1);
    pagmo::vector_double dvs;
    for (size_t i = 0; i < batch; ++i)
      for (size_t g = 0; g < low.size(); ++g)
        dvs.push_back(std::uniform_real_distribution<double>(low[g], high[g])(random));
    const auto start = std::chrono::steady_clock::now();
    const pagmo::vector_double fitness = pagmo::bfe(ThreadEvaluator{workers})(problem, dvs);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::ofstream out(argv[5]);
    for (size_t i = 0; i < batch; ++i) {
      const pagmo::vector_double x(dvs.begin() + static_cast<long>(i * low.size()),
                                   dvs.begin() + static_cast<long>((i + 1) * low.size()));
      const Genotype g = gait.moduleGenotype(x);
      for (const auto& m : g.modules)
        out << formatNumber(m.amplitude) << ' ' << formatNumber(m.offset) << ' ' << formatNumber(m.phase) << ' ';
      out << formatNumber(g.frequency) << ' ' << formatNumber(-100.0 * fitness[i]) << '\n';
    }
    std::printf("%.2f\n", static_cast<double>(batch) / seconds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
