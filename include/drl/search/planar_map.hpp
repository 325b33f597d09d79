#pragma once
// A 2D reference map ready for registration: points, their line normals and one search
// structure built once over them, shared by every stage (tracking, recovery, validation).
// Built once per map, never per scan.

#include <Eigen/Core>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/filters/grid_map_normals.hpp"
#include "drl/search/lookup_grid.hpp"

namespace drl {

template <class Search = LookupGrid2>
struct PlanarMap {
  using SearchType = Search;
  using Vec = Eigen::Vector2f;
  std::vector<Eigen::Vector2f> points;
  std::vector<Eigen::Vector2f> normals;  // empty, or one per point
  Search search;

  bool hasNormals() const { return !normals.empty() && normals.size() == points.size(); }
  bool empty() const { return points.empty(); }

  /// Builds the search structure for queries up to max_distance (the largest correspondence
  /// or inlier distance any stage uses).
  void build(float max_distance) {
    if (points.empty()) throw Error("planar map: the map has no points");
    search.build(points, max_distance);
  }

  static PlanarMap fromCloud(PlanarMapCloud cloud, float max_distance, Search search = {}) {
    PlanarMap m;
    m.points = std::move(cloud.points);
    m.normals = std::move(cloud.normals);
    m.search = std::move(search);
    m.build(max_distance);
    return m;
  }
};

}  // namespace drl
