#pragma once
// Keeps points whose distance from the sensor-cloud origin (the robot) lies in [min, max].
// Non-finite points are always dropped.

#include <limits>
#include <vector>

namespace drl {

struct RangeFilter {
  float min_range = 0.0f;
  float max_range = std::numeric_limits<float>::infinity();

  template <class Vec>
  void filter(const std::vector<Vec>& in, std::vector<Vec>& out) const {
    out.clear();
    const float lo = min_range * min_range, hi = max_range * max_range;
    for (const Vec& p : in) {
      const float d = p.squaredNorm();
      if (p.allFinite() && d >= lo && d <= hi) out.push_back(p);
    }
  }
};

}  // namespace drl
