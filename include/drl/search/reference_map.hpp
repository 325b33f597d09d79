#pragma once
// A reference map ready for registration, 2D or 3D: points, optional normals (line normals in
// 2D, surface normals in 3D) and one search structure built once over them, shared by every
// stage (tracking, recovery, validation). Built once per map, never per scan. Policies
// needing more per-map data (NDT cells, GICP covariances) precompute it in their prepare(map)
// hook, which the Localizer calls once when the map is set.
// PlanarMap (planar_map.hpp) and SpatialMap (spatial_map.hpp) are this with their default
// search structures.

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"

namespace drl {

template <int Dim, class Search>
struct ReferenceMap {
  static_assert(Dim == 2 || Dim == 3, "ReferenceMap: a 2D or a 3D map");
  using SearchType = Search;
  using Vec = Eigen::Matrix<float, Dim, 1>;
  std::vector<Vec> points;
  std::vector<Vec> normals;  // empty, or one unit normal per point
  Search search;

  bool hasNormals() const { return !normals.empty() && normals.size() == points.size(); }
  bool empty() const { return points.empty(); }

  /// Builds the search structure for queries up to max_distance (the largest correspondence
  /// or inlier distance any stage uses).
  void build(float max_distance) {
    if (points.empty()) {
      throw Error(std::string(Dim == 2 ? "planar" : "spatial") + " map: the map has no points");
    }
    search.build(points, max_distance);
  }

  /// A map built from any cloud with `points` and `normals` (e.g. PlanarMapCloud), moved in.
  template <class Cloud>
  static ReferenceMap fromCloud(Cloud cloud, float max_distance, Search search = {}) {
    ReferenceMap m;
    m.points = std::move(cloud.points);
    m.normals = std::move(cloud.normals);
    m.search = std::move(search);
    m.build(max_distance);
    return m;
  }
};

}  // namespace drl
