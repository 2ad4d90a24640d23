// SPDX-License-Identifier: GPL-3.0-or-later
// The optimisers `evolve --algorithm` names, as pagmo algorithms, and the evaluator they use.
#pragma once

#include <pagmo/algorithm.hpp>
#include <pagmo/bfe.hpp>
#include <string>

#include "hormodular/evolve/evolution.hpp"

namespace hormodular {

// The smallest population the algorithm runs with; 0 for a name it does not know.
unsigned minimumPopulation(const std::string& algorithm);
// One generation of the configuration's algorithm, seeded with its seed + 1 (the population is
// drawn with the seed); the batch algorithms evaluate through `evaluator`.
pagmo::algorithm makeAlgorithm(const EvolutionConfig& config, const pagmo::bfe& evaluator);
// Gives a resumed algorithm its evaluator again (a checkpoint holds none that works).
void attachEvaluator(pagmo::algorithm& algorithm, const pagmo::bfe& evaluator);

}  // namespace hormodular
