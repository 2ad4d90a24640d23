// SPDX-License-Identifier: GPL-3.0-or-later
#include "evolve_request/evolve_request.hpp"

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "app/run_setup.hpp"
#include "hormodular/files.hpp"
#include "hormodular/numbers.hpp"

namespace hormodular::app {

const std::vector<EvolveOption>& evolveOptions() {
  static const std::vector<EvolveOption> options = [] {
    std::vector<EvolveOption> all;
    const auto add = [&all](const std::string& names, bool shapesTheRun) {
      std::istringstream words(names);
      for (std::string name; words >> name;) all.push_back({name, shapesTheRun});
    };
    add("out resume algorithm population generations eval-time seed bounds protocol gait-model loss duplicate "
        "latency-ms drift-ppm random-phase force physics module settings dt friction torque-limit speed-limit "
        "position-gain velocity-gain armature contact-time-constant solver-iterations terrain aggregate terrain-seeds "
        "fitness objectives",
        true);
    add("workers mpi no-video", false);
    return all;
  }();
  return options;
}

void checkNewOrResumed(const EvolveRequest& r) {
  const auto named = [&r](const std::string& flag) { return spelled(flag, r.style); };
  if (r.resume.empty() && (r.robot.empty() || r.out.empty()))
    throw Error(r.style == OptionStyle::Cli ? "give ROBOT.xml --out DIR for a new run, or --resume DIR"
                                            : "give a robot file and out=DIR for a new run, or resume=DIR");
  if (!r.resume.empty() && !r.out.empty())
    throw Error(named("--resume") + " DIR continues a run in DIR; drop " + named("--out"));
}

void refuseChangesOnResume(const EvolveRequest& r, const std::vector<std::string>& given) {
  if (r.resume.empty()) return;
  const auto& all = evolveOptions();
  for (const std::string& name : given) {
    const auto option = std::find_if(all.begin(), all.end(), [&name](const EvolveOption& o) { return o.name == name; });
    if (option == all.end() || !option->shapesTheRun || name == "resume" || name == "out") continue;
    const std::string named = spelled(option->flag(), r.style);
    throw Error(named + ": the run in " + r.resume + " keeps what it was started with (run.json); " +
                spelled("--resume", r.style) + " continues it as it is: drop " + named + ", or start a new run with " +
                spelled("--out", r.style));
  }
}

void checkRunFolderFree(const EvolveRequest& r) {
  if (r.force || r.out.empty() || !std::filesystem::is_directory(r.out)) return;
  FolderLock lock(r.out);  // a folder another process is running in: that first, naming its PID
  const bool holdsRun = EvolutionRun::holdsRun(r.out);
  lock.removeIfCreated();
  if (!holdsRun) return;
  throw Error({r.out, 0}, "this folder already holds an evolution run: continue it with " +
                              spelledWith("--resume", r.out, r.style) + ", or start over with " +
                              (r.style == OptionStyle::Cli ? "--force" : "force=True"));
}

EvolutionConfig evolutionConfig(const EvolveRequest& r, std::uint64_t drawnSeed) {
  const OptionStyle style = r.style;
  const auto named = [style](const std::string& flag) { return spelled(flag, style); };
  EvolutionConfig c;
  if (!r.objectives.empty()) {
    if (r.fitness != kDefaultFitnessName)
      throw Error(named("--objectives") + " and " + named("--fitness") + ": give one (" + named("--objectives") +
                  " names every measure a candidate is scored on)");
    c.evaluation.objectives = parseObjectives(r.objectives, named("--objectives"));
  }
  c.algorithm = !r.algorithm.empty() ? r.algorithm : r.objectives.empty() ? "de" : "nsga2";
  checkNumber(r.population, populationRule(), {}, named("--population"));
  checkNumber(r.generations, generationsRule(), {}, named("--generations"));
  c.population = r.population;
  c.generations = r.generations;
  checkNumber(r.evaluationTime, evaluationTimeRule(), {}, named("--eval-time"));
  c.evaluationTime = r.evaluationTime;
  const std::uint64_t seed = r.seed.value_or(drawnSeed);
  checkNumber(static_cast<double>(seed), seedRule(), {}, named("--seed"));
  c.seed = static_cast<unsigned>(seed);
  SettingsRequest flat = r.sim;
  flat.terrains.clear();
  c.settings = flat.resolve();  // settings.json: the terrains are the evaluation's (run.json)
  SettingsRequest terrains = r.sim;
  terrains.style = style;
  c.evaluation.terrains = terrains.parsedTerrains();
  if (r.terrainSeeds) {
    checkNumber(*r.terrainSeeds, NumberRule::wholeBetween(1, 100), {}, named("--terrain-seeds"));
    c.evaluation.terrains = drawTerrainSeeds(c.evaluation.terrains, *r.terrainSeeds, named("--terrain-seeds"));
  }
  c.evaluation.aggregateMin = parseAggregate(r.aggregate, c.evaluation.terrains.size(), named("--aggregate"));
  if (!r.bounds.empty()) c.bounds = GenotypeBounds::parse(r.bounds, c.bounds);
  c.protocol = chooseProtocol(r.protocol, std::nullopt, style);
  if (!r.gaitModel.empty()) {
    gaitModels().get(r.gaitModel, named("--gait-model"));
    c.evaluation.gaitModel = r.gaitModel;
  }
  c.evaluation.fitness = parseFitness(r.fitness, named("--fitness"));
  options::loss().check(r.transport.loss, style);
  options::duplicate().check(r.transport.duplicate, style);
  options::latencyMs().check(r.transport.latencyMs, style);
  options::driftPpm().check(r.transport.driftPpm, style);
  c.evaluation.transport = r.transport;
  c.evaluation.transport.seed = c.seed;
  if (c.evaluation.transport.concurrent() && !c.protocol.definition().supportsConcurrent())
    throw Error(named("--loss") + ", " + named("--duplicate") + ", " + named("--latency-ms") + ", " +
                named("--drift-ppm") + " and " + named("--random-phase") + ": the " + c.protocol.name() +
                " protocol does not run on the concurrent transport (use " + named("--protocol") + " tree)");
  validateEvolutionConfig(c);
  return c;
}

}  // namespace hormodular::app
