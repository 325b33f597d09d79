#pragma once
// Summary statistics of per-pose errors, as reported in the DRL paper's tables (mean and
// standard deviation over all pose updates), plus the robust figures a reader needs to spot
// outliers (median, 95th percentile, maximum) and the RMSE used by ATE-style benchmarks.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace drl::eval {

struct ErrorStatistics {
  std::size_t count = 0;
  double mean = std::numeric_limits<double>::quiet_NaN();
  /// Sample standard deviation (Bessel-corrected, divides by n - 1); 0 for a single value.
  double std_dev = std::numeric_limits<double>::quiet_NaN();
  double median = std::numeric_limits<double>::quiet_NaN();
  /// 95th percentile, linear interpolation between closest ranks (position 0.95 * (n - 1) in
  /// the sorted values: the default of numpy.percentile and R type 7).
  double p95 = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
  /// Root mean square, the ATE figure of the TUM RGB-D benchmark (Sturm et al., IROS 2012).
  double rmse = std::numeric_limits<double>::quiet_NaN();
};

/// Percentile q in [0, 1] of already sorted values, linear interpolation between closest ranks.
inline double percentileSorted(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return sorted[lo] + frac * (sorted[hi] - sorted[lo]);
}

/// Statistics of the values; every figure is NaN (count 0) when there are none.
inline ErrorStatistics statistics(std::vector<double> values) {
  ErrorStatistics s;
  s.count = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const auto n = static_cast<double>(values.size());
  double sum = 0.0;
  double sum_sq = 0.0;
  for (double v : values) {
    sum += v;
    sum_sq += v * v;
  }
  s.mean = sum / n;
  // Two-pass variance: the one-pass sum_sq formula loses precision when errors are large
  // relative to their spread.
  double ss = 0.0;
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  s.std_dev = values.size() > 1 ? std::sqrt(ss / (n - 1.0)) : 0.0;
  s.median = percentileSorted(values, 0.5);
  s.p95 = percentileSorted(values, 0.95);
  s.max = values.back();
  s.rmse = std::sqrt(sum_sq / n);
  return s;
}

}  // namespace drl::eval
