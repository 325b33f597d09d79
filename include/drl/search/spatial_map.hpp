#pragma once
// A 3D reference map ready for registration: points, optional normals and one search
// structure built once over them, shared by every stage (tracking, recovery, validation).
// Policies needing more per-map data (NDT cells, GICP covariances) precompute it in their
// prepare(map) hook, which the Localizer calls once when the map is set.

#include <Eigen/Core>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/search/kdtree.hpp"

namespace drl {

template <class Search = KdTree3>
struct SpatialMap {
  using SearchType = Search;
  using Vec = Eigen::Vector3f;
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;  // empty, or one unit normal per point
  Search search;

  bool hasNormals() const { return !normals.empty() && normals.size() == points.size(); }
  bool empty() const { return points.empty(); }

  /// Builds the search structure for queries up to max_distance.
  void build(float max_distance) {
    if (points.empty()) throw Error("spatial map: the map has no points");
    search.build(points, max_distance);
  }
};

}  // namespace drl
