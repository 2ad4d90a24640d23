// SPDX-License-Identifier: GPL-3.0-or-later
#include "study/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace hormodular::study {
namespace {

TEST(Quantile, InterpolatesBetweenOrderStatisticsLikeNumpy) {
  // numpy.quantile([1, 2, 3, 4], [0, .25, .5, .75, 1]) = 1, 1.75, 2.5, 3.25, 4
  const std::vector<double> v{4, 1, 3, 2};
  EXPECT_DOUBLE_EQ(quantile(v, 0), 1);
  EXPECT_DOUBLE_EQ(quantile(v, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(quantile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile(v, 0.75), 3.25);
  EXPECT_DOUBLE_EQ(quantile(v, 1), 4);
  EXPECT_DOUBLE_EQ(quantile({7}, 0.25), 7);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

TEST(MannWhitney, TheScipyDocumentationExample) {
  // scipy.stats.mannwhitneyu(males, females): U = 17, exact two-sided p = 0.1111 (= 1/9).
  const MannWhitney t = mannWhitney({19, 22, 16, 29, 24}, {20, 11, 17, 12});
  EXPECT_DOUBLE_EQ(t.u, 17);
  EXPECT_TRUE(t.exact);
  EXPECT_NEAR(t.pValue, 1.0 / 9.0, 1e-12);
  EXPECT_DOUBLE_EQ(t.a12, 17.0 / 20.0);
  // The other way round: U' = na·nb − U, the same p, A = 1 − A.
  const MannWhitney back = mannWhitney({20, 11, 17, 12}, {19, 22, 16, 29, 24});
  EXPECT_DOUBLE_EQ(back.u, 3);
  EXPECT_NEAR(back.pValue, t.pValue, 1e-12);
  EXPECT_DOUBLE_EQ(back.a12, 0.15);
}

TEST(MannWhitney, CompleteSeparationOfThreeAgainstThree) {
  // One subset in C(6, 3) = 20 is this extreme on each side: p = 2/20.
  const MannWhitney t = mannWhitney({1, 2, 3}, {4, 5, 6});
  EXPECT_DOUBLE_EQ(t.u, 0);
  EXPECT_NEAR(t.pValue, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(t.a12, 0);
  EXPECT_DOUBLE_EQ(mannWhitney({5, 5}, {5, 5, 5}).pValue, 1);
  EXPECT_DOUBLE_EQ(mannWhitney({5, 5}, {5, 5, 5}).a12, 0.5);
}

// The exact p-value by brute force: every way of choosing na of the pooled values as sample a.
double bruteForceP(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> pooled(a);
  pooled.insert(pooled.end(), b.begin(), b.end());
  auto uOf = [&](unsigned mask) {
    double u = 0;
    for (std::size_t i = 0; i < pooled.size(); ++i)
      for (std::size_t j = 0; j < pooled.size(); ++j)
        if ((mask >> i & 1u) && !(mask >> j & 1u)) u += pooled[i] > pooled[j] ? 1 : pooled[i] == pooled[j] ? 0.5 : 0;
    return u;
  };
  const double observed = uOf((1u << a.size()) - 1);
  double total = 0, below = 0, above = 0;
  for (unsigned mask = 0; mask < (1u << pooled.size()); ++mask) {
    if (static_cast<std::size_t>(__builtin_popcount(mask)) != a.size()) continue;
    const double u = uOf(mask);
    total += 1;
    below += u <= observed + 1e-9;
    above += u >= observed - 1e-9;
  }
  return std::min(1.0, 2 * std::min(below, above) / total);
}

TEST(MannWhitney, ExactWithTiesEqualsBruteForceEnumeration) {
  const std::vector<std::pair<std::vector<double>, std::vector<double>>> cases = {
      {{1, 2, 2, 3, 5}, {2, 3, 3, 4, 6, 6}},
      {{8.8, 8.8, 9.1, 12.0}, {7.5, 8.8, 8.8, 8.8}},
      {{1, 1, 1, 2}, {2, 2, 3, 3, 3, 3}},
      {{0.5, 3.25, 7, 7, 7, 9}, {1, 3.25, 3.25, 10, 11, 12}},
  };
  for (const auto& [a, b] : cases) {
    const MannWhitney t = mannWhitney(a, b);
    EXPECT_TRUE(t.exact);
    EXPECT_NEAR(t.pValue, bruteForceP(a, b), 1e-12);
  }
}

TEST(MannWhitney, LargeSamplesUseTheNormalApproximation) {
  std::vector<double> a, b;
  for (int i = 0; i < 40; ++i) {
    a.push_back(i);
    b.push_back(i + 10);
  }
  const MannWhitney t = mannWhitney(a, b);
  EXPECT_FALSE(t.exact);
  // a_i > b_j iff i > j + 10: 29 − j pairs for each j ≤ 28, 435 in all; 30 ties (i = j + 10) count
  // half: U = 450.
  EXPECT_DOUBLE_EQ(t.u, 450);
  // 30 tie pairs: variance 1600/12 · (81 − 30·6/6320); z = (800 − 450 − 0.5) / sd = 3.3637, two-sided
  // p = erfc(z/√2) = 7.6917e-4 (computed by hand in Python).
  EXPECT_NEAR(t.pValue, 7.6917e-4, 1e-7);
  EXPECT_THROW(mannWhitney({}, {1}), std::invalid_argument);
}

}  // namespace
}  // namespace hormodular::study
