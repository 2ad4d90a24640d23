// SPDX-License-Identifier: GPL-3.0-or-later
// Differential evolution rand/1/bin that evaluates each generation as one batch (so a generation
// spreads over threads or MPI ranks), with results bit-identical to pagmo::de variant 7 for the
// same seed: like pagmo's, every trial vector is built from the previous generation.
#pragma once

#include <pagmo/algorithm.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/rng.hpp>
#include <pagmo/s11n.hpp>

namespace hormodular {

class BatchDe {
 public:
  BatchDe(unsigned generations = 1, double F = 1.0, double CR = 0.9, unsigned seed = 0);

  pagmo::population evolve(pagmo::population population) const;
  void set_bfe(const pagmo::bfe& evaluator) { bfe_ = evaluator; }
  std::string get_name() const { return "DE rand/1/bin, batch evaluation"; }
  void set_seed(unsigned seed);

  template <class Archive>
  void serialize(Archive& ar, unsigned) {
    ar& generations_& F_& CR_& seed_& engine_;
  }

 private:
  unsigned generations_ = 1;
  double F_ = 1.0;
  double CR_ = 0.9;
  unsigned seed_ = 0;
  mutable pagmo::detail::random_engine_type engine_;
  pagmo::bfe bfe_;  // not saved: set again after loading
};

}  // namespace hormodular

PAGMO_S11N_ALGORITHM_EXPORT_KEY(hormodular::BatchDe)
