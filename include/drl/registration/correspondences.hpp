#pragma once
// The correspondence search of the 6 DoF point-to-map registrations and fit checks: each finite
// source point moved by (R, t) and matched to its nearest map point, kept within a distance.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "drl/search/spatial_map.hpp"

namespace drl::detail {

/// Calls match(j, p, squared_distance) for every finite source point s whose transform
/// p = R s + t has its nearest map point j within sqrt(max_d2); `match` does the per-pair work
/// (residual, weights, accumulation) of the caller's objective.
template <class Search, class Match>
void forEachCorrespondence(const SpatialMap<Search>& map,
                           const std::vector<Eigen::Vector3f>& source, const Eigen::Matrix3f& R,
                           const Eigen::Vector3f& t, float max_d2, Match&& match) {
  for (const Eigen::Vector3f& s : source) {
    if (!s.allFinite()) continue;
    const Eigen::Vector3f p = R * s + t;
    const Nearest nn = map.search.nearest(p);
    if (!nn.found() || nn.squared_distance > max_d2) continue;
    match(static_cast<std::size_t>(nn.index), p, nn.squared_distance);
  }
}

}  // namespace drl::detail
