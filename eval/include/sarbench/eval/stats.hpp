#pragma once
// Summary statistics of benchmark samples: quantiles, the Wilson score interval of a success rate, and
// seeded percentile-bootstrap intervals for a median. All deterministic for a given seed.

#include <cstdint>
#include <utility>
#include <vector>

namespace sarbench::eval {

/// Quantile q in [0, 1] with linear interpolation between order statistics (numpy's default);
/// NaN for an empty sample.
double quantile(std::vector<double> v, double q);

/// Wilson score 95 % interval of `successes` out of `n` (z = 1.959963984540054); {0, 1} when n = 0.
std::pair<double, double> wilson_interval(std::int64_t successes, std::int64_t n);

/// Percentile-bootstrap 95 % interval of the median: `resamples` resamples of the sample with replacement
/// (xoshiro256** seeded with `seed`, Rng::below per draw), the median of each (the quantile above), then
/// the 2.5 % and 97.5 % quantiles of those medians. {NaN, NaN} for an empty sample.
std::pair<double, double> bootstrap_median_interval(const std::vector<double>& sample, std::uint64_t seed,
                                                    int resamples = 2000);

/// Median, 5 %, 95 % quantiles, mean and the bootstrap interval of the median of one sample.
struct SampleSummary {
  std::size_t n = 0;
  double median = 0, p5 = 0, p95 = 0, mean = 0, min = 0, max = 0;
  std::pair<double, double> median_ci95{0, 0};
};
SampleSummary summarize_sample(const std::vector<double>& sample, std::uint64_t seed);

/// Geometric mean of positive values (NaN if empty).
double geometric_mean(const std::vector<double>& v);

}  // namespace sarbench::eval
