#pragma once
// Free-space consistency of a pose estimate: a laser beam travels through free space from the
// sensor to the point it hit, so at the right pose no beam passes through a part of the map
// that is occupied before it reaches its end. Inlier metrics alone (paper section 2.5) cannot
// see a wrong pose against a dense map (an inverted or all-occupied grid, a mirrored laser, a
// map of another building): every scan point is near *some* map point there, but the beams
// then cross walls. This counts the beams that do.
//
// Each checked beam is walked from the sensor origin towards its end point by sphere tracing
// over the map's own nearest-neighbour search (LookupGrid2, VoxelHash3, KdTree3): the step is
// the distance to the nearest map point less the search's quantisation bound and the
// clearance, so open space costs a few lookups per beam and no map point closer than the
// clearance to the beam is stepped over. A beam is inconsistent with the map when
//  - the sensor origin itself lies on the map (a map point within the inlier distance: every
//    beam then is), or
//  - it passes within `clearance` of a map point farther than `end_margin` before its end
//    point, and its end point is off the map (no map point within the inlier distance): it
//    sees through a wall into space the map does not hold.
// A beam that crosses a mapped object and ends on mapped structure behind it is counted apart
// (crossings): that is usually the world having changed (a box taken away, a door opened
// between two mapped rooms), which the map update repairs, not a wrong pose; but it is also
// how a mirrored scan inside a closed room looks, so a static world may reject on it too.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drl/search/nearest.hpp"
#include "drl/validation/validation_config.hpp"

namespace drl {

struct FreeSpaceCount {
  std::uint32_t beams = 0;       // beams checked
  std::uint32_t crossings = 0;   // beams that pass a map point before their end
  std::uint32_t violations = 0;  // ... of them ending off the map, or all when the origin is on it
};

namespace detail {

/// How much farther than the true nearest map point a search's stored nearest point may be
/// (m): quantised searches store the point nearest to a cell's centre, at most one cell
/// diagonal off for a query inside the cell, plus one cell for the wavefront's choice; exact
/// searches (a kd-tree) have none.
template <class Search, int Dim>
float nearestSlack(const Search& search) {
  if constexpr (requires { search.resolution; })
    return search.resolution * (std::sqrt(static_cast<float>(Dim)) + 1.0f);
  else
    return 0.0f;
}

}  // namespace detail

/// Beams of `source` (robot frame) placed at the pose (R, t) in the map frame, from the sensor
/// at `origin` (robot frame): at most c.free_space_beams of them, evenly strided over the cloud.
template <class Map, class Vec, class Rot>
FreeSpaceCount countBeamsThroughMap(const ValidationConfig& c, const Map& map,
                                    const std::vector<Vec>& source, const Rot& R, const Vec& t,
                                    const Vec& origin) {
  FreeSpaceCount count;
  if (source.empty() || c.free_space_beams == 0) return count;
  constexpr int kDim = Vec::RowsAtCompileTime;
  constexpr int kMaxStepsPerBeam = 512;  // bounds the cost of a beam grazing a long wall
  const float clearance =
      c.free_space_clearance > 0.0f ? c.free_space_clearance : 0.5f * c.inlier_distance;
  const float end_margin =
      c.free_space_end_margin > 0.0f ? c.free_space_end_margin : 2.0f * c.inlier_distance;
  const float slack = detail::nearestSlack<decltype(map.search), kDim>(map.search);
  const float far = map.search.maxDistance();
  const float min_step = std::max(clearance, 1e-3f);
  const std::size_t stride =
      std::max<std::size_t>(1, (source.size() + c.free_space_beams - 1) / c.free_space_beams);
  const float inlier_d2 = c.inlier_distance * c.inlier_distance;
  const Vec o = R * origin + t;
  // A sensor inside occupied map space (a dense or inverted map, a pose inside a wall): no
  // beam can be consistent.
  const Nearest at_origin = map.search.nearest(o);
  const bool origin_in_map = at_origin.found() && at_origin.squared_distance <= inlier_d2;
  for (std::size_t i = 0; i < source.size(); i += stride) {
    const Vec e = R * source[i] + t;
    const float length = (e - o).norm();
    if (!(length > end_margin)) continue;  // too short to say anything (or not finite)
    const Vec dir = (e - o) / length;
    const float limit = length - end_margin;
    ++count.beams;
    if (origin_in_map) {
      ++count.crossings;
      ++count.violations;
      continue;
    }
    bool crossed = false;
    float u = 0.0f;
    for (int step = 0; step < kMaxStepsPerBeam && u < limit; ++step) {
      const Nearest nn = map.search.nearest(o + u * dir);
      const float d = nn.found() ? std::sqrt(nn.squared_distance) : far;
      if (nn.found() && d <= clearance) {
        crossed = true;
        break;
      }
      u += std::max(d - slack - clearance, min_step);
    }
    if (!crossed) continue;
    ++count.crossings;
    const Nearest at_end = map.search.nearest(e);
    if (!(at_end.found() && at_end.squared_distance <= inlier_d2)) ++count.violations;
  }
  return count;
}

}  // namespace drl
