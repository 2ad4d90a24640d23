// SPDX-License-Identifier: GPL-3.0-or-later
// The statistics of a study report (docs/studies.md): quantiles, the two-sided Mann–Whitney U test
// and the Vargha–Delaney effect size.
#pragma once

#include <vector>

namespace hormodular::study {

// The q-quantile of `values` (q in [0, 1]) with linear interpolation between order statistics
// (Hyndman & Fan type 7, numpy's and R's default). NaN for no values.
double quantile(std::vector<double> values, double q);

struct MannWhitney {
  double u = 0;        // U of the first sample: pairs (a, b) with a > b, plus half the ties
  double pValue = 1;   // two-sided
  double a12 = 0.5;    // Vargha–Delaney A: P(a > b) + P(a = b) / 2 = u / (na · nb)
  bool exact = false;  // the p-value is the exact permutation one (else the normal approximation)
};

// The two-sided Mann–Whitney U test of `a` against `b` (midranks for ties). The p-value is exact —
// the permutation distribution of U given the ties, counted — when na + nb ≤ kExactLimit, else
// the normal approximation with the tie correction and a continuity correction. Both samples must
// hold at least one value.
inline constexpr int kExactLimit = 60;
MannWhitney mannWhitney(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace hormodular::study
