// SPDX-License-Identifier: GPL-3.0-or-later
// The optimisers `evolve --algorithm` names: a registry of EvolutionAlgorithm (name, one-line help,
// the smallest population it runs with, and how to make its pagmo algorithm), like every named
// thing (hormodular/registry.hpp). A new one is one class and one registerEvolutionAlgorithm(); a
// plugin's pagmo algorithm must be registered with pagmo's serialisation (PAGMO_S11N_ALGORITHM_EXPORT)
// for its checkpoints to resume.
#pragma once

#include <pagmo/algorithm.hpp>
#include <pagmo/bfe.hpp>
#include <string>

#include "hormodular/evolve/evolution.hpp"
#include "hormodular/registry.hpp"

namespace hormodular {

class EvolutionAlgorithm {
 public:
  virtual ~EvolutionAlgorithm() = default;
  virtual std::string name() const = 0;
  virtual std::string help() const = 0;
  virtual unsigned minimumPopulation() const = 0;
  // True for an algorithm of several objectives (evolve --objectives), false for one of one.
  virtual bool multiObjective() const { return false; }
  // Why the algorithm cannot run `population` beyond its minimum ("" when it can).
  virtual std::string populationProblem(unsigned population) const {
    (void)population;
    return {};
  }
  // One generation of the algorithm, seeded with `seed`; a batch algorithm evaluates through `evaluator`.
  virtual pagmo::algorithm make(unsigned seed, const pagmo::bfe& evaluator) const = 0;
  // Gives a resumed algorithm its evaluator again (a checkpoint holds none that works).
  virtual void attachEvaluator(pagmo::algorithm& algorithm, const pagmo::bfe& evaluator) const {
    (void)algorithm;
    (void)evaluator;
  }
};

using EvolutionAlgorithmRegistry = Registry<EvolutionAlgorithm>;
const EvolutionAlgorithmRegistry& evolutionAlgorithms();
void registerEvolutionAlgorithm(std::shared_ptr<const EvolutionAlgorithm> algorithm);

// The smallest population the algorithm runs with; 0 for a name it does not know.
unsigned minimumPopulation(const std::string& algorithm);
// One generation of the configuration's algorithm, seeded with its seed + 1 (the population is
// drawn with the seed); the batch algorithms evaluate through `evaluator`.
pagmo::algorithm makeAlgorithm(const EvolutionConfig& config, const pagmo::bfe& evaluator);
// Gives a resumed algorithm its evaluator again.
void attachEvaluator(const EvolutionConfig& config, pagmo::algorithm& algorithm, const pagmo::bfe& evaluator);

}  // namespace hormodular
