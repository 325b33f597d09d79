#pragma once
// Axis-aligned bounding box of the finite points of a cloud (non-finite points are skipped,
// as every grid built over a sensor cloud must skip them), with their count.

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <vector>

namespace drl {

template <class Vec>
struct FiniteBounds {
  Vec lo = Vec::Constant(std::numeric_limits<typename Vec::Scalar>::infinity());
  Vec hi = Vec::Constant(-std::numeric_limits<typename Vec::Scalar>::infinity());
  std::size_t finite = 0;  // points inside the box; lo > hi when 0
};

template <class Vec>
FiniteBounds<Vec> finiteBounds(const std::vector<Vec>& points) {
  FiniteBounds<Vec> b;
  for (const Vec& p : points) {
    if (!p.allFinite()) continue;
    b.lo = b.lo.cwiseMin(p);
    b.hi = b.hi.cwiseMax(p);
    ++b.finite;
  }
  return b;
}

}  // namespace drl
