// SPDX-License-Identifier: GPL-3.0-or-later
// What an evolution is asked to do, whichever face asks: `hormodular evolve` (src/cli) fills an
// EvolveRequest from its flags, hormodular.evolve (src/python) from its keywords, and both turn it
// into the run's configuration here. It sits above the application layer, beside it: it links
// evolution, which the application layer must not.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/run_request.hpp"
#include "hormodular/evolve/evolution.hpp"

namespace hormodular::app {

// Every option of an evolution, by its CLI name ("eval-time"): the one list both faces are
// checked against (tests/python/test_evolve_options.py).
struct EvolveOption {
  std::string name;
  // False for what only says how the run is carried out (--workers, --mpi, --no-video): a
  // resumed run takes those, and refuses every other option (its run.json keeps them).
  bool shapesTheRun = true;

  std::string flag() const { return "--" + name; }
};
const std::vector<EvolveOption>& evolveOptions();

struct EvolveRequest {
  std::string robot;      // the robot file (a new run; with resume, optional: where the file is now)
  std::string out;        // the run folder to create
  std::string resume;     // or the run folder to continue
  std::string algorithm;  // empty: de, or nsga2 with objectives
  unsigned population = 40;
  unsigned generations = 16;
  double evaluationTime = 30;                 // simulated seconds per evaluation
  std::optional<std::uint64_t> seed;          // none: drawn (and recorded in run.json)
  std::string bounds;                         // "A=0:80,O=-45:45,…"; empty: the defaults
  std::string protocol;                       // empty: the tree protocol
  std::string gaitModel;                      // empty: sinusoid
  std::string fitness = kDefaultFitnessName;  // "speed", or another registered measure's spec
  std::string objectives;                     // "speed,cost-of-transport": several; empty: one, the fitness
  TransportSettings transport;                // loss, duplicate, latency, drift, random phase
  SettingsRequest sim;                        // the physics; its terrains are the evaluation's terrain set
  std::string aggregate = "mean";
  std::optional<unsigned> terrainSeeds;
  bool force = false;
  OptionStyle style = OptionStyle::Cli;  // how errors name the options
};

// Throws Error unless the request is a new run (ROBOT and out) or a resumed one (resume, no out).
void checkNewOrResumed(const EvolveRequest& request);
// A resumed run is the run in its folder: an option that would change it is an error, never
// silently ignored. `given`: the options the caller gave, by CLI name.
void refuseChangesOnResume(const EvolveRequest& request, const std::vector<std::string>& given);
// Throws Error unless `out` is free for a new run (or force starts it over), naming the options;
// EvolutionRun::create() checks again, under the folder's lock.
void checkRunFolderFree(const EvolveRequest& request);
// A new run's configuration, checked; `seed` when the request gives none.
EvolutionConfig evolutionConfig(const EvolveRequest& request, std::uint64_t drawnSeed);

}  // namespace hormodular::app
