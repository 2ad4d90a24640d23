// SPDX-License-Identifier: GPL-3.0-or-later
#include "evolve/batch_de.hpp"

#include <numeric>
#include <pagmo/utils/generic.hpp>
#include <random>

#include "hormodular/error.hpp"

namespace hormodular {

BatchDe::BatchDe(unsigned generations, double F, double CR, unsigned seed)
    : generations_(generations), F_(F), CR_(CR), seed_(seed), engine_(seed) {
  if (F < 0 || F > 1 || CR < 0 || CR > 1) throw Error("DE: F and CR must be in [0, 1]");
}

void BatchDe::set_seed(unsigned seed) {
  seed_ = seed;
  engine_.seed(seed);
}

pagmo::population BatchDe::evolve(pagmo::population pop) const {
  auto& problem = pop.get_problem();
  const auto dim = problem.get_nx();
  const auto [lb, ub] = problem.get_bounds();
  const auto NP = pop.size();
  if (generations_ == 0) return pop;
  if (NP < 5) throw Error("DE needs a population of at least 5, got " + std::to_string(NP));

  std::uniform_real_distribution<double> drng(0., 1.);
  std::uniform_int_distribution<pagmo::vector_double::size_type> cIdx(0u, dim - 1u);
  std::vector<pagmo::vector_double::size_type> r(5);
  for (unsigned gen = 0; gen < generations_; ++gen) {
    const auto old = pop.get_x();
    const auto fit = pop.get_f();
    // Draw every trial vector first, consuming the generator in pagmo::de's order (selection of 5
    // indices by Durstenfeld's shuffle, the binomial crossover, the random bound repair).
    pagmo::vector_double trials;
    trials.reserve(NP * dim);
    for (pagmo::population::size_type i = 0; i < NP; ++i) {
      std::vector<pagmo::vector_double::size_type> idxs(NP);
      std::iota(idxs.begin(), idxs.end(), pagmo::vector_double::size_type(0));
      for (unsigned j = 0; j < 5u; ++j) {
        const auto idx = std::uniform_int_distribution<pagmo::vector_double::size_type>(0u, NP - 1u - j)(engine_);
        r[j] = idxs[idx];
        std::swap(idxs[idx], idxs[NP - 1u - j]);
      }
      pagmo::vector_double tmp = old[i];
      auto n = cIdx(engine_);
      for (std::size_t L = 0; L < dim; ++L) {
        if (drng(engine_) < CR_ || L + 1u == dim) tmp[n] = old[r[0]][n] + F_ * (old[r[1]][n] - old[r[2]][n]);
        n = (n + 1u) % dim;
      }
      pagmo::detail::force_bounds_random(tmp, lb, ub, engine_);
      trials.insert(trials.end(), tmp.begin(), tmp.end());
    }
    const pagmo::vector_double newFitness = bfe_(problem, trials);
    for (pagmo::population::size_type i = 0; i < NP; ++i) {
      if (newFitness[i] <= fit[i][0]) {
        pagmo::vector_double x(trials.begin() + static_cast<long>(i * dim),
                               trials.begin() + static_cast<long>((i + 1) * dim));
        pop.set_xf(i, x, {newFitness[i]});
      }
    }
  }
  return pop;
}

}  // namespace hormodular

PAGMO_S11N_ALGORITHM_IMPLEMENT(hormodular::BatchDe)
