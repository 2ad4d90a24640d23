// SPDX-License-Identifier: GPL-3.0-or-later
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/commands.hpp"
#include "cli/evolve_cli.hpp"
#include "cli/number_option.hpp"
#include "cli/run_options.hpp"
#include "evolve/mpi.hpp"
#include "evolve/pareto_front.hpp"
#include "evolve_request/evolve_request.hpp"
#include "hormodular/evolve/algorithms.hpp"
#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/viz/plots.hpp"
#include "hormodular/viz/render.hpp"

namespace hormodular::cli {

namespace {

std::string evolutionAlgorithmsHelp() {
  std::vector<std::string> described;
  for (const auto& algorithm : evolutionAlgorithms().entries())
    described.push_back(algorithm->name() + " (" + algorithm->help() + ")");
  return namesInWords(described);
}

// The run (shared with Python's evolve), and how this process carries it out.
struct EvolveArgs {
  EvolveRequest run;
  unsigned workers = std::max(1u, std::thread::hardware_concurrency());
  bool mpi = false;
  bool noVideo = false;
};

class Progress {
 public:
  Progress(unsigned generations, std::string unit)
      : generations_(generations), unit_(unit.empty() ? "" : " " + unit), tty_(::isatty(2)) {}
  void operator()(const GenerationRecord& r) {
    const double rate = r.elapsed > 0 ? static_cast<double>(r.evaluations) / r.elapsed : 0;
    const double perGeneration = r.generation > 0 ? r.elapsed / r.generation : r.elapsed;
    std::ostringstream line;
    line << std::fixed << "generation " << r.generation << "/" << generations_ << "  best " << std::setprecision(2)
         << r.best << unit_ << "  mean " << r.mean << unit_ << "  " << std::setprecision(1) << rate
         << " evaluations/s  ETA " << durationText(perGeneration * (generations_ - r.generation));
    if (tty_)
      std::cerr << "\r\033[K" << line.str() << std::flush;
    else
      std::cerr << line.str() << "\n";
    if (tty_ && r.generation == generations_) std::cerr << "\n";
  }

 private:
  unsigned generations_;
  std::string unit_;  // " cm/s"
  bool tty_;
};

// Every flag is one of the evolution's options (evolveOptions(), which Python's evolve is checked
// against too): a flag added here alone fails at start-up, and the options' test with it.
void requireListedOptions(const CLI::App& sub) {
  const auto& listed = evolveOptions();
  for (const CLI::Option* option : sub.get_options()) {
    const std::string name = option->get_name();
    if (option->get_positional() || name == "--help") continue;
    if (std::none_of(listed.begin(), listed.end(), [&name](const EvolveOption& o) { return o.flag() == name; }))
      throw std::logic_error("evolve: " + name + " is not in evolveOptions() (src/evolve_request/evolve_request.cpp)");
  }
}

pagmo::bfe makeEvaluator(const EvolveArgs& args) {
  if (args.mpi) return pagmo::bfe(MpiEvaluator{});
  if (args.workers < 1) throw Error("--workers must be at least 1");
  return pagmo::bfe(ThreadEvaluator{args.workers, nullptr});
}

// Names only the files really written.
void report(const EvolutionRun& run, const std::vector<std::string>& pictures) {
  const auto& log = run.log();
  const Fitness& fitness = run.config().evaluation.fitness;
  const FitnessMeasure& measure = fitness.definition();
  const std::string unit = measure.unit().empty() ? "" : " " + measure.unit();
  const auto& objectives = run.config().evaluation.objectives;
  if (!objectives.empty()) {
    const GenerationRecord& last = log.back();
    std::cout << std::fixed << std::setprecision(2) << "\nPareto front of " << objectivesSpec(objectives) << ": "
              << last.frontSize << " members, hypervolume " << std::setprecision(1) << last.hypervolume << " after "
              << run.generation() << " generations, " << last.evaluations << " evaluations, wall time "
              << durationText(last.elapsed) << "\n"
              << "each member: " << run.folder().string() << "/front/K (" << kFrontFile
              << " gives its scores); walk one with --gaits " << run.folder().string() << "/front/1"
              << (run.config().evaluation.closedLoop() ? ""
                                                       : ", or as evaluated with --open-loop --params " +
                                                             run.folder().string() + "/front/1/gait.genotype")
              << "\n"
              << "run folder " << run.folder().string() << ":";
    for (const auto& file : run.outputs()) std::cout << " " << file;
    for (const auto& picture : pictures) std::cout << " " << picture;
    std::cout << "\n";
    return;
  }
  std::cout << std::fixed << std::setprecision(2) << "\nbest " << (fitness.isDefault() ? "speed" : fitnessSpec(fitness))
            << " " << run.bestShownScore() << unit << " after " << run.generation()
            << " generations (generation 0 best: " << log.front().best << unit << "), " << log.back().evaluations
            << " evaluations, wall time " << durationText(log.back().elapsed) << "\n"
            << "run folder " << run.folder().string() << ":";
  std::string separator = " ";
  for (const auto& file : run.outputs()) {
    std::cout << separator << file;
    separator = ", ";
  }
  for (const auto& picture : pictures) std::cout << ", " << picture;
  std::cout << "\n";
}

// What a person looks at first: the fitness curve and a video of the best gait. Skipped with a note
// when gnuplot or offscreen rendering is not available. Returns the files written.
std::vector<std::string> writePictures(const EvolutionRun& run, bool video) {
  std::vector<std::string> written;
  try {
    plotFitness(run.folder(), run.folder(), PlotFormat::Png);
    written.push_back("fitness.png");
  } catch (const Error& e) {
    std::cerr << "note: no fitness.png: " << e.what() << "\n";
  }
  if (const auto& objectives = run.config().evaluation.objectives; !objectives.empty()) try {
      const auto scores = run.populationScores();
      std::vector<FrontPoint> front, population;
      for (const auto i : run.front()) front.push_back({scores[i][0], scores[i][1]});
      for (const auto& s : scores) population.push_back({s[0], s[1]});
      const auto axis = [](const Fitness& f) {
        const std::string unit = f.definition().unit();
        return fitnessSpec(f) + (unit.empty() ? "" : " (" + unit + ")");
      };
      plotFront(front, population, "Pareto front after generation " + std::to_string(run.generation()),
                axis(objectives[0]), axis(objectives[1]), run.folder() / "front.png");
      written.push_back("front.png");
    } catch (const Error& e) {
      std::cerr << "note: no front.png: " << e.what() << "\n";
    }
  if (!video) return written;
  try {
    const GaitProblem& problem = run.problem();
    const auto model = MujocoModel::build(problem.robot(), problem.settings());
    std::unique_ptr<RobotController> controller;
    RunOptions options;
    options.duration = problem.evaluationTime();
    if (problem.evaluation().closedLoop()) {
      KeyedGait keyed = keyGenotype(problem.robot(), run.best(), problem.protocol());
      keyed.model = problem.gaitModel();
      controller = keyedHormoneController(problem.robot(), keyed, problem.gaitModel(), problem.evaluation().transport);
      options.communicationPeriod = problem.evaluation().transport.commPeriod;
    } else {
      controller = std::make_unique<OpenLoopController>(run.best());
    }
    RenderJob job;
    job.view.gl = glBackendFromEnvironment();
    renderRun(model, *controller, options, job, (run.folder() / "best.mp4").string());
    written.push_back("best.mp4");
  } catch (const Error& e) {
    std::cerr << "note: no best.mp4: " << e.what() << "\n";
  }
  return written;
}

void evolve(EvolveArgs& args) {
  const EvolveRequest& request = args.run;
  const bool resuming = !request.resume.empty();
  checkNewOrResumed(request);

  const int rank = startRanks(args.mpi);
  // Checked on every rank alike, so that all ranks agree on a bad argument: rank 0 reports it, every
  // rank stops cleanly. Under MPI that includes reading the robot (or the run folder) and building
  // the problem the workers evaluate, so a missing or bad file is no worker's error alone.
  GaitProblem problem;
  try {
    if (!resuming) {
      const EvolutionConfig c = evolutionConfig(request, 0);
      if (args.mpi)
        problem = GaitProblem(readTextFile(request.robot), request.robot, c.settings, c.bounds, c.evaluationTime,
                              c.protocol, c.evaluation);
    } else if (args.mpi) {
      problem = EvolutionRun::problemInFolder(request.resume);
    }
  } catch (const std::exception& e) {
    if (!args.mpi) throw;
    stopRanksAfterReporting(rank, e);
  }
  if (rank != 0) {
    serveAsWorker(rank, [&] { runMpiWorker(pagmo::problem(problem)); });
    return;
  }

  try {
    const pagmo::bfe evaluator = makeEvaluator(args);
    std::optional<EvolutionRun> run;
    if (resuming) {
      run.emplace(EvolutionRun::resume(
          request.resume, evaluator,
          request.robot.empty() ? std::nullopt : std::optional<std::filesystem::path>(request.robot)));
      std::cerr << "resuming " << request.resume << " at generation " << run->generation() << " of "
                << run->config().generations << "\n";
    } else {
      const EvolutionConfig c = evolutionConfig(request, std::random_device{}());
      std::cerr << "evolving " << request.robot << " with " << c.algorithm << ", population " << c.population << ", "
                << c.generations << " generations of " << c.evaluationTime << " s evaluations, "
                << protocolName(c.protocol) << " protocol, " << c.evaluation.gaitModel << " gait model"
                << (c.evaluation.closedLoop() ? " (evaluated with the hormone controller)" : "") << ", seed " << c.seed
                << ", " << (args.mpi ? std::string("MPI ranks") : std::to_string(args.workers) + " worker thread(s)")
                << "\n";
      checkRunFolderFree(request);
      run.emplace(EvolutionRun::create(request.out, request.robot, c, request.force, evaluator));
    }
    Progress progress(run->config().generations, run->config().evaluation.fitness.definition().unit());
    if (!resuming) progress(run->log().back());  // generation 0
    run->run([&](const GenerationRecord& r) { progress(r); });
    const auto pictures = writePictures(*run, !args.noVideo);
    report(*run, pictures);
  } catch (const std::exception& e) {
    if (!args.mpi) throw;
    stopRanksAfterReporting(rank, e);
  }
  if (args.mpi) mpiStop();
}

}  // namespace

void registerEvolveCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("evolve", kEvolveSummary);
  sub->footer(
      "New run:  hormodular evolve ROBOT.xml --out DIR [options]\n"
      "Resume:   hormodular evolve --resume DIR   (after an interruption, even kill -9)\n"
      "Cluster:  mpirun -n K hormodular evolve ROBOT.xml --out DIR --mpi   (rank 0 runs the algorithm)\n"
      "The result is the same for a given seed whatever the number of workers or ranks.");
  auto args = std::make_shared<EvolveArgs>();
  EvolveRequest& run = args->run;
  sub->add_option("robot", run.robot, "Robot file (XML)");
  sub->add_option("--out", run.out, "Run folder to create");
  sub->add_option("--resume", run.resume, "Continue the run in this folder")->check(existingFolder());
  sub->add_option("--algorithm", run.algorithm,
                  "The optimiser (default de; nsga2 with --objectives): " + evolutionAlgorithmsHelp());
  addNumberOption(sub, "--population", run.population, populationRule(), "Population size (default 40)");
  addNumberOption(sub, "--generations", run.generations, generationsRule(),
                  "Generations after the initial one (default 16)");
  addNumberOption(sub, "--eval-time", run.evaluationTime, evaluationTimeRule(),
                  "Simulated seconds per evaluation (default 30)");
  addNumberOption(sub, "--seed", run.seed, seedRule(), "Random seed (default: drawn and recorded in run.json)");
  sub->add_option("--bounds", run.bounds,
                  "Gene bounds, e.g. A=0:80,O=-45:45,PHI=0:360,F=0:1.5 (defaults A=0:60,O=-15:15)");
  sub->add_option(
      "--protocol", run.protocol,
      "Evolve one parameter set per key of this protocol: tree (default) or thesis; the run's gait table is "
      "keyed for it");
  sub->add_option("--gait-model", run.gaitModel,
                  "Gait model to evolve (default " + std::string(kDefaultGaitModelName) + "): " + gaitModelsHelp() +
                      ". A model's own columns are genes per key too (bounds NAME=min:max); models other than "
                      "the sinusoid are evaluated with the hormone controller");
  sub->add_option("--fitness", run.fitness,
                  "What a candidate is worth, the mean over its terrains (default speed): " + fitnessHelp());
  sub->add_option("--objectives", run.objectives,
                  "Several fitness measures at once, comma-separated (e.g. speed,cost-of-transport): the run "
                  "evolves their Pareto front (front.csv, front/), with nsga2 or moead");
  addTransportOptions(sub, run.transport);
  addNumberOption(sub, "--workers", args->workers, NumberRule::wholeBetween(1, 1024),
                  "Evaluation threads (default: all cores)");
  sub->add_flag("--mpi", args->mpi, "Spread evaluations over MPI ranks (run under mpirun)");
  sub->add_flag("--force", run.force, "Start over in a folder that already holds a run");
  sub->add_flag("--no-video", args->noVideo, "Do not render best.mp4 at the end (fitness.png is still drawn)");
  addSettingsOptions(sub, run.sim, true);
  sub->add_option("--aggregate", run.aggregate,
                  "With several terrains: a candidate's fitness is the mean of its speeds (default) or min");
  addNumberOption(sub, "--terrain-seeds", run.terrainSeeds, NumberRule::wholeBetween(1, 100),
                  "Draw K grounds of each rough terrain (its seed, seed+1, …; fixed for the run, in run.json)");
  requireListedOptions(*sub);
  sub->callback([args, sub] {
    std::vector<std::string> given;
    for (const CLI::Option* option : sub->get_options())
      if (option->count() > 0 && !option->get_positional()) given.push_back(option->get_name().substr(2));
    refuseChangesOnResume(args->run, given);
    evolve(*args);
  });
}

}  // namespace hormodular::cli
