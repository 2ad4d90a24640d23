// SPDX-License-Identifier: GPL-3.0-or-later
#include "study/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace hormodular::study {

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  return values[below] + (position - static_cast<double>(below)) * (values[above] - values[below]);
}

namespace {

// Twice the midrank of every value of the pooled sample (whole numbers), in the order pooled.
std::vector<long> doubledMidranks(const std::vector<double>& pooled) {
  std::vector<std::size_t> order(pooled.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return pooled[x] < pooled[y]; });
  std::vector<long> ranks(pooled.size());
  for (std::size_t start = 0; start < order.size();) {
    std::size_t end = start;
    while (end + 1 < order.size() && pooled[order[end + 1]] == pooled[order[start]]) ++end;
    // Ranks start + 1 … end + 1 share their mean; twice it is start + end + 2.
    for (std::size_t k = start; k <= end; ++k) ranks[order[k]] = static_cast<long>(start + end + 2);
    start = end + 1;
  }
  return ranks;
}

// P(S ≤ s) and P(S ≥ s) for S the sum of `take` of `ranks` drawn without replacement, every subset
// equally likely: the subsets are counted by sum (dynamic programming over the values).
std::pair<double, double> exactTails(const std::vector<long>& ranks, std::size_t take, long observed) {
  const long total = std::accumulate(ranks.begin(), ranks.end(), 0L);
  // ways[k][s]: subsets of k of the values so far with sum s (as long doubles: C(60, 30) ≈ 1.2e17).
  std::vector<std::vector<long double>> ways(take + 1, std::vector<long double>(static_cast<std::size_t>(total) + 1));
  ways[0][0] = 1;
  for (const long r : ranks)
    for (std::size_t k = take; k >= 1; --k)
      for (long s = total; s >= r; --s)
        ways[k][static_cast<std::size_t>(s)] += ways[k - 1][static_cast<std::size_t>(s - r)];
  long double all = 0, atMost = 0, atLeast = 0;
  for (long s = 0; s <= total; ++s) {
    const long double w = ways[take][static_cast<std::size_t>(s)];
    all += w;
    if (s <= observed) atMost += w;
    if (s >= observed) atLeast += w;
  }
  return {static_cast<double>(atMost / all), static_cast<double>(atLeast / all)};
}

double normalUpperTail(double z) {
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

}  // namespace

MannWhitney mannWhitney(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.empty() || b.empty()) throw std::invalid_argument("mannWhitney: a sample is empty");
  std::vector<double> pooled(a);
  pooled.insert(pooled.end(), b.begin(), b.end());
  const std::vector<long> ranks = doubledMidranks(pooled);
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  long doubledSumA = 0;
  for (std::size_t i = 0; i < a.size(); ++i) doubledSumA += ranks[i];
  MannWhitney result;
  result.u = static_cast<double>(doubledSumA) / 2 - na * (na + 1) / 2;
  result.a12 = result.u / (na * nb);
  if (pooled.size() <= static_cast<std::size_t>(kExactLimit)) {
    const auto [below, above] = exactTails(ranks, a.size(), doubledSumA);
    result.pValue = std::min(1.0, 2 * std::min(below, above));
    result.exact = true;
    return result;
  }
  // Normal approximation, variance corrected for ties: n³ − n summed over the tie groups.
  std::vector<double> sorted(pooled);
  std::sort(sorted.begin(), sorted.end());
  double ties = 0;
  for (std::size_t start = 0; start < sorted.size();) {
    std::size_t end = start;
    while (end + 1 < sorted.size() && sorted[end + 1] == sorted[start]) ++end;
    const double t = static_cast<double>(end - start + 1);
    ties += t * t * t - t;
    start = end + 1;
  }
  const double n = na + nb;
  const double variance = na * nb / 12 * ((n + 1) - ties / (n * (n - 1)));
  const double mean = na * nb / 2;
  if (variance <= 0) return result;  // every value equal: no evidence either way, p = 1
  const double z = std::max(0.0, std::abs(result.u - mean) - 0.5) / std::sqrt(variance);
  result.pValue = std::min(1.0, 2 * normalUpperTail(z));
  return result;
}

}  // namespace hormodular::study
