// SPDX-License-Identifier: GPL-3.0-or-later
// `hormodular evolve-rule`: one module rule trained over many bodies (docs/gaits.md "A learned rule").
#include <unistd.h>

#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include "cli/commands.hpp"
#include "cli/evolve_cli.hpp"
#include "cli/number_option.hpp"
#include "hormodular/evolve/evolution.hpp"
#include "hormodular/files.hpp"
#include "hormodular/viz/plots.hpp"
#include "rules/rule_evolution.hpp"
#include "rules/rule_mpi.hpp"

namespace hormodular::cli {

namespace {

struct EvolveRuleArgs {
  RuleEvolutionConfig config;
  std::string out, resume, randomBodies, randomTestBodies, aggregate = "mean", from;
  std::vector<std::string> bodies, testBodies;
  unsigned workers = std::max(1u, std::thread::hardware_concurrency());
  bool noPlot = false, force = false, mpi = false;
};

RuleEvolutionConfig newRunConfig(const EvolveRuleArgs& a) {
  RuleEvolutionConfig c = a.config;
  for (const auto& f : a.bodies) c.bodyFiles.push_back(f);
  for (const auto& f : a.testBodies) c.testBodyFiles.push_back(f);
  if (!a.randomBodies.empty()) c.randomBodies = parseRandomBodies(a.randomBodies, "--random-bodies");
  if (!a.randomTestBodies.empty()) c.randomTestBodies = parseRandomBodies(a.randomTestBodies, "--random-test-bodies");
  c.aggregate = parseRuleAggregate(a.aggregate, "--aggregate");
  if (!a.from.empty()) c.from = a.from;
  c.validate();
  return c;
}

void printGeneration(const RuleEvolution& run, const RuleGenerationRecord& r, double runStart) {
  const unsigned total = run.config().generations;
  const double perGeneration = (r.elapsed - runStart) / std::max(1u, r.generation - (run.generation() - r.generation));
  std::ostringstream line;
  line << std::fixed << std::setprecision(2) << "generation " << r.generation << "/" << total << "  best " << r.best
       << " cm/s  mean " << r.mean;
  if (!std::isnan(r.testMean)) line << "  test mean " << r.testMean << " median " << r.testMedian;
  line << "  elapsed " << durationText(r.elapsed) << "  ETA " << durationText(perGeneration * (total - r.generation));
  std::cerr << line.str() << "\n";
}

void trainRule(EvolveRuleArgs& a, CLI::App* sub, const std::optional<RuleEvolutionConfig>& config);

void runEvolveRule(EvolveRuleArgs& a, CLI::App* sub) {
  const int rank = startRanks(a.mpi);
  // Checked on every rank alike, so that all ranks agree on a bad argument: rank 0 reports it.
  std::optional<RuleEvolutionConfig> config;
  try {
    if (a.out.empty() == a.resume.empty()) throw Error("give --out DIR for a new run, or --resume DIR (one of them)");
    if (!a.resume.empty())
      refuseOptionsOnResume(sub, a.resume, {"--workers", "--no-plot", "--generations", "--mpi"},
                            " (more --generations allowed)");
    else
      config = newRunConfig(a);
  } catch (const std::exception& e) {
    if (!a.mpi) throw;
    stopRanksAfterReporting(rank, e);
  }
  if (rank != 0) {
    serveAsWorker(rank, [] { runRuleMpiWorker(); });
    return;
  }
  try {
    trainRule(a, sub, config);
  } catch (const std::exception& e) {
    if (!a.mpi) throw;
    stopRanksAfterReporting(rank, e);
  }
  if (a.mpi) mpiStop();
}

void trainRule(EvolveRuleArgs& a, CLI::App* sub, const std::optional<RuleEvolutionConfig>& config) {
  Diagnostics notes;
  std::optional<RuleEvolution> run;
  if (!config) {
    std::optional<RuleEvolutionConfig> more;
    if (sub->get_option("--generations")->count() > 0) {
      run.emplace(RuleEvolution::resume(a.resume, a.workers));
      if (a.config.generations < run->config().generations)
        throw Error("--generations " + std::to_string(a.config.generations) + ": the run in " + a.resume +
                    " was asked for " + std::to_string(run->config().generations) +
                    "; it can be given more, not fewer");
      RuleEvolutionConfig c = run->config();
      c.generations = a.config.generations;
      run.reset();
      more = c;
    }
    run.emplace(RuleEvolution::resume(a.resume, a.workers, more));
    if (a.mpi) run->walkWith(mpiRuleWalker(run->config(), a.workers));
  } else {
    refuseOutputOverInput(a.out, {});
    run.emplace(RuleEvolution::create(a.out, *config, a.force, a.workers, &notes,
                                      a.mpi ? mpiRuleWalker(*config, a.workers) : RuleWalker{}));
  }
  printDiagnostics(notes);
  std::cerr << "training a rule of " << run->config().hidden << " hidden units ("
            << ModuleRule::parameterCount(run->config().hidden) << " weights) on " << run->trainingBodies().size()
            << " bodies, testing on " << run->testBodies().size() << "; CMA-ES, population " << run->config().population
            << ", " << run->config().generations << " generations\n";
  const double runStart = run->log().empty() ? 0 : run->log().back().elapsed;
  run->run([&](const RuleGenerationRecord& r) { printGeneration(*run, r, runStart); });
  if (!a.noPlot) {
    try {
      plotFitness(run->folder(), run->folder(), PlotFormat::Png);
    } catch (const std::exception& e) {
      std::cerr << "note: no fitness.png: " << e.what() << "\n";
    }
  }
  const std::string best = (run->folder() / "best.rule").string();
  std::cout << "best rule: " << best << "  " << std::fixed << std::setprecision(2) << run->bestFitness() * 100
            << " cm/s (" << ruleAggregateName(run->config().aggregate) << " over the training bodies)\n"
            << "walk one:  hormodular simulate "
            << (run->folder() / "bodies" / (run->trainingBodies()[0].name + ".xml")).string()
            << " --gait-model rule:" << best << "\n";
}

}  // namespace

void registerEvolveRuleCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("evolve-rule", kEvolveRuleSummary);
  sub->footer(
      "New run:   hormodular evolve-rule --out DIR --random-bodies 12:5:20:1 [--test-bodies ROBOT.xml…]\n"
      "Continue:  hormodular evolve-rule --resume DIR [--generations MORE]   (after an interruption, even kill -9)\n"
      "Cluster:   mpirun -n K hormodular evolve-rule --out DIR --random-bodies 12:5:20:1 --mpi   (rank 0 runs the "
      "loop)\n"
      "Walk:      hormodular simulate ROBOT.xml --gait-model rule:DIR/best.rule");
  auto a = std::make_shared<EvolveRuleArgs>();
  auto& c = a->config;
  const auto byDefault = [](double value) { return " (default " + formatNumber(value) + ")"; };
  sub->add_option("--out", a->out, "Run folder (new or empty): run.json, bodies/, log.csv, best.rule");
  sub->add_option("--resume", a->resume, "Continue the run in this folder")->check(existingFolder());
  sub->add_flag("--force", a->force, "Replace an earlier rule-evolution run in --out");
  sub->add_option("--bodies", a->bodies, "Training bodies (robot files)")->check(existingFile());
  sub->add_option("--random-bodies", a->randomBodies,
                  "N:MIN:MAX:SEED: N random trees of MIN to MAX modules (generate-robot --tree M --seed SEED*1000+i)");
  sub->add_option("--test-bodies", a->testBodies, "Test bodies, walked by each generation's best, never selected on")
      ->check(existingFile());
  sub->add_option("--random-test-bodies", a->randomTestBodies, "N:MIN:MAX:SEED random test trees, as --random-bodies");
  addNumberOption(sub, "--hidden", c.hidden, NumberRule::wholeBetween(0, kMaxRuleHidden),
                  "Hidden units of the rule's network (0: linear)" + byDefault(c.hidden));
  addNumberOption(sub, "--population", c.population, NumberRule::wholeBetween(5, 10000),
                  "CMA-ES' population" + byDefault(c.population));
  addNumberOption(sub, "--generations", c.generations, generationsRule(), "Generations" + byDefault(c.generations));
  addNumberOption(sub, "--seed", c.seed, seedRule(), "Seed of CMA-ES" + byDefault(c.seed));
  addNumberOption(sub, "--eval-time", c.evaluationTime, evaluationTimeRule(),
                  "Simulated seconds each body walks" + byDefault(c.evaluationTime));
  addNumberOption(sub, "--sigma", c.sigma, NumberRule{0, 1, true, false, ""},
                  "CMA-ES' first step, a share of the weights' range [-5, 5]" + byDefault(c.sigma));
  sub->add_option("--aggregate", a->aggregate, "A rule's fitness over the bodies: mean (the default), min or median");
  sub->add_option("--from", a->from, "The rule to start from (default: the round-3 travelling wave)")
      ->check(existingFile());
  addNumberOption(sub, "--workers", a->workers, NumberRule::wholeBetween(1, 1024),
                  "Threads, one body each (default: all cores); the result does not depend on it");
  sub->add_flag("--no-plot", a->noPlot, "Do not draw fitness.png");
  sub->add_flag("--mpi", a->mpi,
                "Spread the (rule, body) walks over MPI ranks (run under mpirun; rank 0 runs the loop); the result "
                "does not depend on it");
  sub->callback([a, sub] { runEvolveRule(*a, sub); });
}

}  // namespace hormodular::cli
