#pragma once
// A time budget per update instead of a fixed point count. The paper's low-power trade-off
// (section 3, Table 3: an Atom N2800 needed 125 sensor points where an i7 ran 500) made
// automatic: the Localizer measures each update's time on the machine it runs on and sets the
// next update's sample size from it, so that the update stays within max_update_time.
//
// A feedback on the measured time rather than a cost model: an update's cost is a part that
// follows the sample (registration, most of validation) plus parts that do not (filtering the
// raw scan, the free-space check's beams, the covariance), in proportions that differ between
// machines and scans. The sample shrinks at once in proportion to an overrun (at most halved
// per update) and grows by at most 10 % per update while there is room, towards the time
// aim x budget. The aim itself tracks the 95th percentile: each update over the budget lowers
// it by 10 %, each one within raises it by 0.5 %, which balances when 1 update in 22 (4.5 %)
// runs over, whatever the scatter of the update times on this machine and data (a stochastic
// approximation of the quantile). Below the cost of min_points the budget cannot be met; the
// report's point_budget then stays at min_points.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "drl/core/error.hpp"

namespace drl {

struct UpdateTimeBudgetConfig {
  /// s: the time one update should stay within (95th percentile); 0: no budget, the
  /// preprocessing's max_points is the sample size of every update.
  double max_update_time = 0.0;
  /// The fewest points the budget samples down to (validation needs enough), and the most:
  /// the preprocessing's max_points.
  std::uint32_t min_points = 50;

  bool active() const { return max_update_time > 0.0; }
  void validate() const {
    if (!(max_update_time >= 0.0) || !std::isfinite(max_update_time))
      throw Error("preprocessing.max_update_time must be finite and >= 0 (0: no time budget)");
    if (min_points == 0) throw Error("preprocessing.min_points must be at least 1");
  }
};

class UpdateTimeBudget {
 public:
  /// The sample size for the next update, in [min_points, max_points]; max_points until an
  /// update has been observed.
  std::uint32_t points(const UpdateTimeBudgetConfig& c, std::uint32_t max_points) const {
    if (next_ == 0) return max_points;
    return std::clamp(next_, std::min(c.min_points, max_points), max_points);
  }

  /// Learns from an update that took `seconds` with `sampled` points registered.
  void observe(const UpdateTimeBudgetConfig& c, double seconds, std::uint32_t sampled) {
    if (sampled == 0 || !(seconds > 0.0) || !std::isfinite(seconds)) return;
    aim_ = std::clamp(seconds > c.max_update_time ? aim_ * 0.9 : aim_ * 1.005, kMinAim, kMaxAim);
    const double ratio = aim_ * c.max_update_time / seconds;
    const double factor = ratio < 1.0 ? std::max(0.5, ratio) : std::min(1.1, std::sqrt(ratio));
    // From the points the update really had (a sparse scan may have had fewer than allowed).
    const double next = std::ceil(static_cast<double>(sampled) * factor);
    next_ = next >= 4.0e9 ? 4'000'000'000u : static_cast<std::uint32_t>(std::max(1.0, next));
  }

  /// The share of the budget the sample size aims at (see the file comment).
  double aim() const { return aim_; }

 private:
  static constexpr double kMinAim = 0.2, kMaxAim = 0.95;
  double aim_ = 0.7;
  std::uint32_t next_ = 0;  // 0: nothing observed yet
};

}  // namespace drl
