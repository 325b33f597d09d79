#pragma once
// A reference map ready for registration, 2D or 3D: points, optional normals (line normals in
// 2D, surface normals in 3D) and one search structure built once over them, shared by every
// stage (tracking, recovery, validation). Built once per map, never per scan. Policies
// needing more per-map data (NDT cells, GICP covariances) precompute it in their prepare(map)
// hook, which the Localizer calls once when the map is set.
// PlanarMap (planar_map.hpp) and SpatialMap (spatial_map.hpp) are this with their default
// search structures.

#include <Eigen/Core>
#include <cstdint>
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

  /// In-place updates for maps that change (drl/mapping/), when the search structure has
  /// them (LookupGrid2, VoxelHash3): O(cells that change), never a rebuild. The normal is
  /// stored when the map has normals. removePoint moves the last point to index k, so every
  /// index stays dense and the search structure's indices stay those of `points`.
  void insertPoint(const Vec& p, const Vec& normal = Vec::Zero()) requires requires(Search& s) {
    s.insert(p);
  }
  {
    const bool with_normals = hasNormals() || (points.empty() && normal != Vec::Zero());
    search.insert(p);  // first: it throws on a point it cannot take, leaving the map as it was
    points.push_back(p);
    if (with_normals) normals.push_back(normal);
  }
  void removePoint(std::size_t k) requires requires(Search& s) { s.remove(std::int32_t{0}); }
  {
    if (k >= points.size()) throw Error("map: no point " + std::to_string(k) + " to remove");
    search.remove(static_cast<std::int32_t>(k));
    const bool with_normals = hasNormals();
    points[k] = points.back();
    points.pop_back();
    if (with_normals) {
      normals[k] = normals.back();
      normals.pop_back();
    }
  }

  /// Point k moved to `p` (its normal kept), the search structure's cells around both places
  /// re-assigned: removePoint(k) then insertPoint(p) in one update, and no other index moves.
  void movePoint(std::size_t k, const Vec& p) requires requires(Search& s) {
    s.move(std::int32_t{0}, p);
  }
  {
    if (k >= points.size()) throw Error("map: no point " + std::to_string(k) + " to move");
    search.move(static_cast<std::int32_t>(k), p);  // first: it throws on a point it cannot take
    points[k] = p;
  }

  /// Point k moved to `p` where the search structure can do so without re-assigning its
  /// cells (VoxelHash3::nudge: small moves only; see there).
  void nudgePoint(std::size_t k, const Vec& p) requires requires(Search& s) {
    s.nudge(std::int32_t{0}, p);
  }
  {
    if (k >= points.size()) throw Error("map: no point " + std::to_string(k) + " to move");
    search.nudge(static_cast<std::int32_t>(k), p);
    points[k] = p;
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
