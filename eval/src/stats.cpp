#include "sarbench/eval/stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sarbench/core/rng.hpp"

namespace sarbench::eval {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Median of a multiset given as counts over the sorted sample (O(n)): the same interpolation as
// quantile(v, 0.5).
double median_of_counts(const std::vector<double>& sorted, const std::vector<int>& counts, std::size_t n) {
  const std::size_t lo_rank = (n - 1) / 2, hi_rank = n / 2;  // 0-based ranks of the two middle values
  double lo = kNaN, hi = kNaN;
  std::size_t seen = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] == 0) continue;
    const std::size_t next = seen + static_cast<std::size_t>(counts[i]);
    if (std::isnan(lo) && lo_rank < next) lo = sorted[i];
    if (hi_rank < next) {
      hi = sorted[i];
      break;
    }
    seen = next;
  }
  return lo + 0.5 * (hi - lo);
}
}  // namespace

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::pair<double, double> wilson_interval(std::int64_t successes, std::int64_t n) {
  if (n <= 0) return {0.0, 1.0};
  constexpr double z = 1.959963984540054;
  const double nn = static_cast<double>(n), p = static_cast<double>(successes) / nn;
  const double denom = 1.0 + z * z / nn;
  const double centre = (p + z * z / (2.0 * nn)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z * z / (4.0 * nn * nn)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::pair<double, double> bootstrap_median_interval(const std::vector<double>& sample, std::uint64_t seed,
                                                    int resamples) {
  if (sample.empty()) return {kNaN, kNaN};
  std::vector<double> sorted = sample;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t n = sorted.size();
  Rng rng(seed);
  std::vector<int> counts(n);
  std::vector<double> medians;
  medians.reserve(static_cast<std::size_t>(resamples));
  for (int b = 0; b < resamples; ++b) {
    std::fill(counts.begin(), counts.end(), 0);
    for (std::size_t k = 0; k < n; ++k) ++counts[rng.below(n)];
    medians.push_back(median_of_counts(sorted, counts, n));
  }
  return {quantile(medians, 0.025), quantile(medians, 0.975)};
}

SampleSummary summarize_sample(const std::vector<double>& sample, std::uint64_t seed) {
  SampleSummary s;
  s.n = sample.size();
  if (sample.empty()) {
    s.median = s.p5 = s.p95 = s.mean = s.min = s.max = kNaN;
    s.median_ci95 = {kNaN, kNaN};
    return s;
  }
  s.median = quantile(sample, 0.5);
  s.p5 = quantile(sample, 0.05);
  s.p95 = quantile(sample, 0.95);
  double sum = 0;
  for (const double x : sample) sum += x;
  s.mean = sum / static_cast<double>(sample.size());
  s.min = *std::min_element(sample.begin(), sample.end());
  s.max = *std::max_element(sample.begin(), sample.end());
  s.median_ci95 = bootstrap_median_interval(sample, seed);
  return s;
}

double geometric_mean(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0;
  for (const double x : v) s += std::log(x);
  return std::exp(s / static_cast<double>(v.size()));
}

}  // namespace sarbench::eval
