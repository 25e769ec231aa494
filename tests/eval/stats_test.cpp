#include "sarbench/eval/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace sarbench::eval {
namespace {

TEST(Stats, QuantilesInterpolateLikeNumpy) {
  EXPECT_DOUBLE_EQ(quantile({3, 1, 2}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(quantile({1, 2, 3, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile({1, 2, 3, 4, 5}, 0.05), 1.2);  // numpy.percentile([1..5], 5)
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

TEST(Stats, WilsonIntervalMatchesTheClosedForm) {
  // statsmodels.stats.proportion.proportion_confint(8, 10, method="wilson")
  const auto [lo, hi] = wilson_interval(8, 10);
  EXPECT_NEAR(lo, 0.4901624, 1e-6);
  EXPECT_NEAR(hi, 0.9433178, 1e-6);
  const auto all = wilson_interval(40, 40);
  EXPECT_NEAR(all.first, 0.9123781, 1e-6);
  EXPECT_DOUBLE_EQ(all.second, 1.0);
  EXPECT_EQ(wilson_interval(0, 0), std::make_pair(0.0, 1.0));
}

TEST(Stats, BootstrapIsSeededAndBracketsTheMedian) {
  std::vector<double> v;
  for (int i = 0; i < 101; ++i) v.push_back(std::sqrt(static_cast<double>((i * 37) % 101)));
  const auto a = bootstrap_median_interval(v, 7), b = bootstrap_median_interval(v, 7);
  EXPECT_EQ(a, b);
  // With few resamples the interval's ends move with the seed.
  EXPECT_NE(bootstrap_median_interval(v, 7, 15), bootstrap_median_interval(v, 8, 15));
  const double m = quantile(v, 0.5);
  EXPECT_LT(a.first, m);
  EXPECT_GT(a.second, m);
  // A constant sample has a degenerate interval.
  EXPECT_EQ(bootstrap_median_interval({2, 2, 2}, 1), std::make_pair(2.0, 2.0));
  const SampleSummary s = summarize_sample({1, 2, 3, 4}, 3);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_EQ(s.n, 4U);
}

TEST(Stats, BootstrapMedianOfCountsEqualsTheSortedMedian) {
  // Even-sized resamples interpolate between the two middle values, as quantile(., 0.5) does: a
  // two-value sample resampled has medians in {1, 1.5, 2}, so the interval stays inside [1, 2].
  const auto ci = bootstrap_median_interval({1, 2}, 11, 4000);
  EXPECT_GE(ci.first, 1.0);
  EXPECT_LE(ci.second, 2.0);
  EXPECT_DOUBLE_EQ(ci.first, 1.0);
  EXPECT_DOUBLE_EQ(ci.second, 2.0);
}

}  // namespace
}  // namespace sarbench::eval
