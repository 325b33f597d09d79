#pragma once
// The correspondence search of the 6 DoF point-to-map registrations and fit checks: each finite
// source point moved by (R, t) and matched to its nearest map point, kept within a distance.

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <vector>

#include "drl/search/spatial_map.hpp"

namespace drl::detail {

/// Calls match(j, p, squared_distance) for every finite source point s whose transform
/// p = R s + t has its nearest map point j within sqrt(max_d2); `match` does the per-pair work
/// (residual, weights, accumulation) of the caller's objective.
///
/// The lookups run in batches of kBatch points ahead of their matches: a lookup is a chain of
/// dependent reads (voxel block, cell, map point) that often miss the cache, and with the
/// per-pair work in between, the processor's out-of-order window holds about one lookup at a
/// time; a loop of lookups alone overlaps several. The matches keep the source order.
template <class Search, class Match>
void forEachCorrespondence(const SpatialMap<Search>& map,
                           const std::vector<Eigen::Vector3f>& source, const Eigen::Matrix3f& R,
                           const Eigen::Vector3f& t, float max_d2, Match&& match) {
  constexpr std::size_t kBatch = 16;
  Eigen::Vector3f moved[kBatch];
  Nearest found[kBatch];
  for (std::size_t begin = 0; begin < source.size(); begin += kBatch) {
    const std::size_t end = std::min(source.size(), begin + kBatch);
    std::size_t count = 0;
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3f& s = source[i];
      if (!s.allFinite()) continue;
      const Eigen::Vector3f p = R * s + t;
      const Nearest nn = map.search.nearest(p);
      if (!nn.found() || nn.squared_distance > max_d2) continue;
      moved[count] = p;
      found[count] = nn;
      ++count;
    }
    for (std::size_t k = 0; k < count; ++k)
      match(static_cast<std::size_t>(found[k].index), moved[k], found[k].squared_distance);
  }
}

}  // namespace drl::detail
