// SPDX-License-Identifier: GPL-3.0-or-later
// `hormodular evolve-body`: bodies and their gaits evolved together (docs/bodies.md), and
// `evolve-body report`.
#include <unistd.h>

#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include "bodies/body_evolution.hpp"
#include "bodies/body_mpi.hpp"
#include "bodies/body_report.hpp"
#include "cli/commands.hpp"
#include "cli/evolve_cli.hpp"
#include "cli/number_option.hpp"
#include "cli/run_options.hpp"
#include "evolve/mpi.hpp"
#include "hormodular/evolve/algorithms.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/files.hpp"
#include "hormodular/registry.hpp"
#include "hormodular/viz/plots.hpp"

namespace hormodular::cli {

namespace {

struct EvolveBodyArgs {
  bodies::BodyEvolutionConfig config;
  std::string out, resume, modules = "2:12", inheritance = "none", descriptors = "modules,limbs", module, fitness;
  std::vector<std::string> from;
  unsigned workers = std::max(1u, std::thread::hardware_concurrency());
  bool noPlot = false;
  bool mpi = false;
};

class BodyProgress {
 public:
  BodyProgress() : tty_(::isatty(2)) {}
  void operator()(const bodies::Progress& p) {
    std::ostringstream line;
    const double perHour = p.elapsed > 0 ? 3600.0 * p.bodiesDone / p.elapsed : 0;
    line << std::fixed << "body " << p.bodiesDone << "/" << p.bodiesTotal << "  best " << std::setprecision(2) << p.best
         << " cm/s  " << std::setprecision(0) << perHour << " bodies/hour  ETA " << durationText(p.eta);
    if (tty_)
      std::cerr << "\r\033[K" << line.str() << (p.bodiesDone == p.bodiesTotal ? "\n" : "") << std::flush;
    else
      std::cerr << line.str() << "\n";
  }

 private:
  bool tty_;
};

// The run's options from the command line (checked by create()); a new run's only.
bodies::BodyEvolutionConfig newRunConfig(EvolveBodyArgs& a) {
  auto c = a.config;
  parseModuleRange(a.modules, "--modules", c.limits);
  const auto lamarckian = bodies::parseInheritance(a.inheritance);
  if (!lamarckian) throw Error("--inheritance: " + a.inheritance + " is not one of " + bodies::kInheritanceWords);
  c.lamarckian = *lamarckian;
  c.descriptors = splitSpec(a.descriptors, ',');
  if (!a.fitness.empty()) c.fitness = parseFitness(a.fitness, "--fitness");
  if (!a.module.empty()) c.settings = withModule(c.settings, a.module);
  for (const auto& file : a.from) bodies::addStartBody(c, file);
  c.validate();
  return c;
}

void reportBest(const bodies::BodyEvolution& run) {
  const auto best = run.best();
  if (!best) {
    std::cout << "no body could be evaluated (see the failures in " << (run.folder() / "bodies.sqlite").string()
              << ")\n";
    return;
  }
  const auto file = bodies::bodyFile(run.folder(), best->id).string();
  const FitnessMeasure& measure = run.config().fitness.definition();
  std::cout << "best body: " << file << "  " << std::fixed << std::setprecision(2) << best->score << " "
            << measure.unit()
            << (run.config().fitness.isDefault() ? "" : " (" + fitnessSpec(run.config().fitness) + ")") << ", "
            << best->modules << " modules\n"
            << "walk it:   hormodular simulate " << file << " --gaits "
            << bodies::bodyGaitFolder(run.folder(), best->id).string() << " --gait-model " << run.config().gaitModel
            << " --time " << formatNumber(run.config().evaluationTime)
            << (run.config().fitness.isDefault() ? "" : " --fitness " + fitnessSpec(run.config().fitness)) << "\n";
}

void runEvolveBody(EvolveBodyArgs& a, CLI::App* sub) {
  const int rank = startRanks(a.mpi);
  // Checked on every rank alike, so that all ranks agree on a bad argument: rank 0 reports it.
  std::optional<bodies::BodyEvolutionConfig> config;
  try {
    if (a.out.empty() == a.resume.empty()) throw Error("give --out DIR for a new run, or --resume DIR (one of them)");
    if (!a.resume.empty())
      refuseOptionsOnResume(sub, a.resume, {"--workers", "--no-plot", "--mpi"});
    else
      config = newRunConfig(a);
  } catch (const std::exception& e) {
    if (!a.mpi) throw;
    stopRanksAfterReporting(rank, e);
  }
  if (rank != 0) {
    serveAsWorker(rank, [] { bodies::runBodyMpiWorker(); });
    return;
  }
  try {
    auto run = config ? bodies::BodyEvolution::create(a.out, *config) : bodies::BodyEvolution::resume(a.resume);
    BodyProgress progress;
    run.run(a.workers, progress, nullptr, a.mpi ? bodies::mpiBodyEvaluator() : bodies::RemoteEvaluator{});
    if (!a.noPlot) plotFitness(run.folder(), run.folder(), PlotFormat::Png);
    reportBest(run);
  } catch (const std::exception& e) {
    if (!a.mpi) throw;
    stopRanksAfterReporting(rank, e);
  }
  if (a.mpi) mpiStop();
}

}  // namespace

void registerEvolveBodyCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("evolve-body", kEvolveBodySummary);
  sub->footer(
      "New run:   hormodular evolve-body --out DIR [--modules 4:11] [--bodies N] [--algorithm map-elites]\n"
      "Continue:  hormodular evolve-body --resume DIR   (after an interruption, even kill -9)\n"
      "Cluster:   mpirun -n K hormodular evolve-body --out DIR --mpi   (rank 0 runs the loop)\n"
      "Report:    hormodular evolve-body report DIR [--json] [-o REPORT_DIR]\n"
      "Walk one:  hormodular simulate DIR/bodies/B17.xml --gaits DIR/bodies/B17 --gait-model cpg");
  auto a = std::make_shared<EvolveBodyArgs>();
  auto& c = a->config;
  const auto byDefault = [](double value) { return " (default " + formatNumber(value) + ")"; };
  sub->add_option("--out", a->out, "Run folder (new or empty): run.json, bodies.sqlite, bodies/, log.csv");
  sub->add_option("--resume", a->resume, "Continue the run in this folder")->check(existingFolder());
  sub->add_option("--from", a->from, "Start bodies (robot files; the rest of the first population are their mutations)")
      ->check(existingFile());
  sub->add_option("--algorithm", c.algorithm, "generational (mu + lambda; the default) or map-elites")
      ->check(oneOf({"generational", "map-elites"}));
  addNumberOption(sub, "--bodies", c.bodies, bodies::bodyNumberRule("--bodies"),
                  "Bodies evaluated in all" + byDefault(c.bodies));
  addNumberOption(sub, "--population", c.population, bodies::bodyNumberRule("--population"),
                  "Survivors (generational); the first batch of bodies" + byDefault(c.population));
  addNumberOption(sub, "--batch", c.batch, bodies::bodyNumberRule("--batch"),
                  "Bodies made and evaluated together" + byDefault(c.batch));
  addNumberOption(sub, "--crossover", c.crossover, bodies::bodyNumberRule("--crossover"),
                  "Share of children made by crossover" + byDefault(c.crossover));
  sub->add_option("--modules", a->modules, "Modules per body, MIN:MAX (default 2:12, at most 250)");
  addNumberOption(sub, "--max-depth", c.limits.maxDepth, bodies::bodyNumberRule("--max-depth"),
                  "Most connections from module 0 to any module" + byDefault(c.limits.maxDepth));
  addNumberOption(sub, "--seed", c.seed, seedRule(), "Seed of the whole run" + byDefault(c.seed));
  sub->add_option("--descriptors", a->descriptors,
                  "MAP-Elites' two axes, NAME,NAME (modules, limbs, depth; default modules,limbs)");
  sub->add_option("--inner-algorithm", c.innerAlgorithm, "The gait search per body: de or cmaes (default de)");
  addNumberOption(sub, "--inner-budget", c.innerBudget, bodies::bodyNumberRule("--inner-budget"),
                  "Evaluations of each body's gait search" + byDefault(c.innerBudget));
  addNumberOption(sub, "--inner-population", c.innerPopulation, bodies::bodyNumberRule("--inner-population"),
                  "Population of each body's gait search" + byDefault(c.innerPopulation));
  addNumberOption(sub, "--eval-time", c.evaluationTime, evaluationTimeRule(),
                  "Simulated seconds of each gait evaluation" + byDefault(c.evaluationTime));
  sub->add_option("--gait-model", c.gaitModel, "Gait model evolved for every body (default cpg)");
  sub->add_option("--fitness", a->fitness,
                  "What a body's gait scores, higher is better (default speed): " + fitnessHelp());
  sub->add_option(
      "--inheritance", a->inheritance,
      "none (the default), or lamarckian: a child's gait search starts from its parent's gait where their keys agree");
  sub->add_option("--module", a->module, "Module the bodies are built of (default: the thesis module)");
  addNumberOption(sub, "--workers", a->workers, NumberRule::wholeBetween(1, 1024),
                  "Threads, one body each (default: all cores); the result does not depend on it");
  sub->add_flag("--no-plot", a->noPlot, "Do not draw fitness.png");
  sub->add_flag("--mpi", a->mpi, "Spread the bodies over MPI ranks (run under mpirun; rank 0 runs the loop)");
  auto* report = sub->add_subcommand("report", "The best bodies, the MAP-Elites map and the best body's lineage");
  auto reportArgs = std::make_shared<bodies::BodyReportRequest>();
  report->add_option("folder", reportArgs->folder, "Run folder (holding bodies.sqlite)")
      ->required()
      ->check(existingFolder());
  report->add_flag("--json", reportArgs->json, "Print the report as JSON instead of text");
  report->add_option("-o,--out", reportArgs->out, "Also write report.txt, report.json and map.png into this folder");
  report->callback([reportArgs] { bodies::runBodyReport(*reportArgs, std::cout); });
  sub->callback([a, sub, report] {
    if (report->parsed()) {
      for (const CLI::Option* option : sub->get_options())
        if (option->count() > 0)
          throw Error(option->get_name() + ": evolve-body report takes only its folder, --json and -o");
      return;
    }
    runEvolveBody(*a, sub);
  });
}

}  // namespace hormodular::cli
