#pragma once
// DRL's point integration (paper section 2.6; FullIntegration, InliersIntegration,
// OutliersIntegration): registered points are added to the map, all of them, only those near
// the map (densifying what is there) or only those far from it (adding what changed). A point
// is added only into a voxel of voxel_size that holds no map point yet, so driving the same
// loop again does not grow the map, unlike DRL's append. The inlier / outlier split is the
// validator's (a point with a map point within inlier_distance), taken from the update when
// the Localizer provides it and recomputed through the map's search otherwise. New points of a
// map with normals get a PCA normal over the registered points within normal_radius, facing
// the sensor. Each point goes in through ReferenceMap::insertPoint (the search structure's
// incremental update), so the cost follows the number of new points, not the map.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drl/core/voxel_table.hpp"
#include "drl/mapping/map_update_config.hpp"
#include "drl/mapping/map_updater.hpp"
#include "drl/mapping/registered_normal.hpp"
#include "drl/search/nearest.hpp"

namespace drl {

template <int Dim>
class PointIntegration {
 public:
  using Vec = Eigen::Matrix<float, Dim, 1>;
  using Key = Eigen::Matrix<std::int32_t, Dim, 1>;

  PointIntegration() = default;
  explicit PointIntegration(const PointIntegrationConfig& c) : config_(c) { c.validate(); }
  const PointIntegrationConfig& config() const { return config_; }
  std::uint64_t pointsAdded() const { return added_; }

  template <class Map>
  bool update(Map& map, const MapUpdate<Vec>& u) {
    bind(map);
    const float inlier_d2 = config_.inlier_distance * config_.inlier_distance;
    const bool with_normals = map.hasNormals();
    const std::size_t before = map.points.size();
    // The split is against the map the pose was validated on, so it is taken for every point
    // before any is added.
    selected_.assign(u.cloud.size(), 1);
    if (config_.mode != MapUpdateMode::PointsFull) {
      const bool want_inliers = config_.mode == MapUpdateMode::PointsInliers;
      for (std::size_t i = 0; i < u.cloud.size(); ++i) {
        bool inlier;
        if (u.inliers.size() == u.cloud.size()) {
          inlier = u.inliers[i] != 0;
        } else {
          const Nearest n = map.search.nearest(u.cloud[i]);
          inlier = n.found() && n.squared_distance <= inlier_d2;
        }
        selected_[i] = inlier == want_inliers;
      }
    }
    for (std::size_t i = 0; i < u.cloud.size(); ++i) {
      const Vec& p = u.cloud[i];
      if (!selected_[i] || !p.allFinite()) continue;  // never a non-finite point into the map
      Key key;
      if (!keyOf(p, key) || voxels_.find(key) != VoxelTable<Key>::kNone) continue;
      // In a map with normals, a point whose normal cannot be estimated (fewer than Dim
      // neighbours within normal_radius: most likely noise) is left out: point-to-plane
      // registration could not use it, and a saved map would lose its normals. Its voxel
      // stays open for a later update that sees more of the surface.
      const Vec normal =
          with_normals ? registeredPointNormal<Dim>(u, p, config_.normal_radius) : Vec::Zero();
      if (with_normals && normal == Vec::Zero()) continue;
      voxels_.insert(key, 0u);
      map.insertPoint(p, normal);
      ++added_;
    }
    revision_ = map.search.revision();
    return map.points.size() != before;
  }

 private:
  bool keyOf(const Vec& p, Key& key) const {
    for (int a = 0; a < Dim; ++a) {
      const float f = std::floor(p[a] / config_.voxel_size);
      if (!(std::abs(f) < 1.0e9f)) return false;
      key[a] = static_cast<std::int32_t>(f);
    }
    return true;
  }

  /// The voxels holding map points, from the map (once per map; again when it was replaced).
  template <class Map>
  void bind(const Map& map) {
    if (bound_ && map.search.revision() == revision_) return;
    voxels_.clear();
    voxels_.reserve(map.points.size());
    Key key;
    for (const Vec& p : map.points)
      if (keyOf(p, key)) voxels_.insert(key, 0u);
    bound_ = true;
    revision_ = map.search.revision();
  }

  PointIntegrationConfig config_;
  VoxelTable<Key> voxels_;
  std::vector<std::uint8_t> selected_;  // per point of the update, reused
  bool bound_ = false;
  std::uint64_t revision_ = 0;
  std::uint64_t added_ = 0;
};

}  // namespace drl
