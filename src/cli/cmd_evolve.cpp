// SPDX-License-Identifier: GPL-3.0-or-later
#include <unistd.h>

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
#include "hormodular/evolve/evaluators.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"
#include "hormodular/viz/plots.hpp"
#include "hormodular/viz/render.hpp"

namespace hormodular::cli {

namespace {

struct EvolveArgs {
  std::string robot;
  std::string out;
  std::string resume;
  EvolutionConfig config;
  std::optional<unsigned> seed;
  std::string bounds;
  std::string protocol;
  std::string gaitModel;
  TransportSettings transport;
  unsigned workers = std::max(1u, std::thread::hardware_concurrency());
  bool mpi = false;
  bool force = false;
  bool noVideo = false;
  SimulationCli sim;
  std::string aggregate = "mean";
  std::optional<unsigned> terrainSeeds;
};

class Progress {
 public:
  explicit Progress(unsigned generations) : generations_(generations), tty_(::isatty(2)) {}
  void operator()(const GenerationRecord& r) {
    const double rate = r.elapsed > 0 ? static_cast<double>(r.evaluations) / r.elapsed : 0;
    const double perGeneration = r.generation > 0 ? r.elapsed / r.generation : r.elapsed;
    std::ostringstream line;
    line << std::fixed << "generation " << r.generation << "/" << generations_ << "  best " << std::setprecision(2)
         << r.best << " cm/s  mean " << r.mean << " cm/s  " << std::setprecision(1) << rate << " evaluations/s  ETA "
         << durationText(perGeneration * (generations_ - r.generation));
    if (tty_)
      std::cerr << "\r\033[K" << line.str() << std::flush;
    else
      std::cerr << line.str() << "\n";
    if (tty_ && r.generation == generations_) std::cerr << "\n";
  }

 private:
  unsigned generations_;
  bool tty_;
};

pagmo::bfe makeEvaluator(const EvolveArgs& args) {
  if (args.mpi) return pagmo::bfe(MpiEvaluator{});
  if (args.workers < 1) throw Error("--workers must be at least 1");
  return pagmo::bfe(ThreadEvaluator{args.workers, nullptr});
}

// Names only the files really written.
void report(const EvolutionRun& run, const std::vector<std::string>& pictures) {
  const auto& log = run.log();
  std::cout << std::fixed << std::setprecision(2) << "\nbest speed " << 100 * run.bestSpeed() << " cm/s after "
            << run.generation() << " generations (generation 0 best: " << log.front().best << " cm/s), "
            << log.back().evaluations << " evaluations, wall time " << durationText(log.back().elapsed) << "\n"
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

// A new run's configuration from the flags (the seed is drawn here when not given).
EvolutionConfig newRunConfig(const EvolveArgs& args) {
  EvolutionConfig c = args.config;
  SettingsRequest flat = args.sim;
  flat.terrains.clear();
  c.settings = flat.resolve();  // settings.json: the terrains are the evaluation's (run.json)
  c.evaluation.terrains = args.sim.parsedTerrains();
  if (args.terrainSeeds)
    c.evaluation.terrains = drawTerrainSeeds(c.evaluation.terrains, *args.terrainSeeds, "--terrain-seeds");
  c.evaluation.aggregateMin = parseAggregate(args.aggregate, c.evaluation.terrains.size(), "--aggregate");
  if (!args.bounds.empty()) c.bounds = GenotypeBounds::parse(args.bounds, c.bounds);
  c.protocol = chooseProtocol(args.protocol, std::nullopt);
  if (!args.gaitModel.empty()) {
    gaitModels().get(args.gaitModel, "--gait-model");
    c.evaluation.gaitModel = args.gaitModel;
  }
  c.evaluation.transport = args.transport;
  if (c.evaluation.transport.concurrent() && !c.protocol.definition().supportsConcurrent())
    throw Error("--loss, --latency-ms, --drift-ppm and --random-phase: the " + c.protocol.name() +
                " protocol does not run on the concurrent transport (use --protocol tree)");
  return c;
}

void evolve(EvolveArgs& args) {
  const bool resuming = !args.resume.empty();
  if (!resuming && (args.robot.empty() || args.out.empty()))
    throw Error("give ROBOT.xml --out DIR for a new run, or --resume DIR");
  if (resuming && !args.out.empty()) throw Error("--resume DIR continues a run in DIR; drop --out");

  const int rank = startRanks(args.mpi);
  // Checked on every rank alike, so that all ranks agree on a bad argument: rank 0 reports it, every
  // rank stops cleanly. Under MPI that includes reading the robot (or the run folder) and building
  // the problem the workers evaluate, so a missing or bad file is no worker's error alone.
  GaitProblem problem;
  try {
    if (!resuming) {
      EvolutionConfig c = newRunConfig(args);
      c.seed = args.seed.value_or(0);
      c.evaluation.transport.seed = c.seed;
      validateEvolutionConfig(c);
      if (args.mpi)
        problem = GaitProblem(readTextFile(args.robot), args.robot, c.settings, c.bounds, c.evaluationTime, c.protocol,
                              c.evaluation);
    } else if (args.mpi) {
      problem = EvolutionRun::problemInFolder(args.resume);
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
      run.emplace(
          EvolutionRun::resume(args.resume, evaluator,
                               args.robot.empty() ? std::nullopt : std::optional<std::filesystem::path>(args.robot)));
      std::cerr << "resuming " << args.resume << " at generation " << run->generation() << " of "
                << run->config().generations << "\n";
    } else {
      EvolutionConfig c = newRunConfig(args);
      c.seed = args.seed.value_or(std::random_device{}());
      c.evaluation.transport.seed = c.seed;
      validateEvolutionConfig(c);
      std::cerr << "evolving " << args.robot << " with " << c.algorithm << ", population " << c.population << ", "
                << c.generations << " generations of " << c.evaluationTime << " s evaluations, "
                << protocolName(c.protocol) << " protocol, " << c.evaluation.gaitModel << " gait model"
                << (c.evaluation.closedLoop() ? " (evaluated with the hormone controller)" : "") << ", seed " << c.seed
                << ", " << (args.mpi ? std::string("MPI ranks") : std::to_string(args.workers) + " worker thread(s)")
                << "\n";
      run.emplace(EvolutionRun::create(args.out, args.robot, c, args.force, evaluator));
    }
    Progress progress(run->config().generations);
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
  sub->add_option("robot", args->robot, "Robot file (XML)");
  sub->add_option("--out", args->out, "Run folder to create");
  sub->add_option("--resume", args->resume, "Continue the run in this folder")->check(existingFolder());
  sub->add_option("--algorithm", args->config.algorithm,
                  "de (default; rand/1/bin, F=1, CR=0.9), sade, cmaes, pso_gen, bee_colony");
  addNumberOption(sub, "--population", args->config.population, populationRule(), "Population size (default 40)");
  addNumberOption(sub, "--generations", args->config.generations, generationsRule(),
                  "Generations after the initial one (default 16)");
  addNumberOption(sub, "--eval-time", args->config.evaluationTime, evaluationTimeRule(),
                  "Simulated seconds per evaluation (default 30)");
  addNumberOption(sub, "--seed", args->seed, seedRule(), "Random seed (default: drawn and recorded in run.json)");
  sub->add_option("--bounds", args->bounds,
                  "Gene bounds, e.g. A=0:80,O=-45:45,PHI=0:360,F=0:1.5 (defaults A=0:60,O=-15:15)");
  sub->add_option(
      "--protocol", args->protocol,
      "Evolve one parameter set per key of this protocol: tree (default) or thesis; the run's gait table is "
      "keyed for it");
  sub->add_option("--gait-model", args->gaitModel,
                  "Gait model to evolve (default " + std::string(kDefaultGaitModelName) + "): " + gaitModelsHelp() +
                      ". A model's own columns are genes per key too (bounds NAME=min:max); models other than "
                      "the sinusoid are evaluated with the hormone controller");
  addTransportOptions(sub, args->transport);
  addNumberOption(sub, "--workers", args->workers, NumberRule::wholeBetween(1, 1024),
                  "Evaluation threads (default: all cores)");
  sub->add_flag("--mpi", args->mpi, "Spread evaluations over MPI ranks (run under mpirun)");
  sub->add_flag("--force", args->force, "Start over in a folder that already holds a run");
  sub->add_flag("--no-video", args->noVideo, "Do not render best.mp4 at the end (fitness.png is still drawn)");
  addSettingsOptions(sub, args->sim, true);
  sub->add_option("--aggregate", args->aggregate,
                  "With several terrains: a candidate's fitness is the mean of its speeds (default) or min");
  addNumberOption(sub, "--terrain-seeds", args->terrainSeeds, NumberRule::wholeBetween(1, 100),
                  "Draw K grounds of each rough terrain (its seed, seed+1, …; fixed for the run, in run.json)");
  sub->callback([args, sub] {
    // A resumed run is the run in its folder (run.json, the checkpoint): an option that would
    // change it is an error, never silently ignored. Only how it runs may change.
    if (!args->resume.empty())
      for (const CLI::Option* option : sub->get_options()) {
        const std::string name = option->get_name();
        if (option->count() == 0 || option->get_positional() || name == "--resume" || name == "--out" ||
            name == "--workers" || name == "--mpi" || name == "--no-video")
          continue;
        throw Error(option->get_name() + ": the run in " + args->resume +
                    " keeps what it was started with (run.json); --resume continues it as it is: drop " +
                    option->get_name() + ", or start a new run with --out");
      }
    evolve(*args);
  });
}

}  // namespace hormodular::cli
