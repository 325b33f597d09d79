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
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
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
  /// Moves of a map point to the mean of its returns (merge_limit > 0), over all updates.
  std::uint64_t pointsMoved() const { return moved_; }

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
    // Merging first: it moves the points that returns near them refine (points-outliers then
    // adds only returns far from every point, so no return does both).
    if (config_.merge_limit > 0) mergeReturns(map, u, inlier_d2);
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
      if (config_.merge_limit > 0) {
        weights_.push_back(1);
        placed_.push_back(p);
        means_.push_back(p);
      }
      ++added_;
    }
    revision_ = map.search.revision();
    return map.points.size() != before;
  }

 private:
  /// merge_limit > 0: every finite return within inlier_distance of a map point is averaged
  /// into its nearest point, which becomes the mean of the returns it has had (its weight,
  /// capped at merge_limit so an old point still follows a slow change): the map converges to
  /// the surface under range noise instead of keeping one noisy return per voxel. A point
  /// moves to its mean only once the mean has left it by more than a twentieth of the voxel
  /// (the mean itself is kept exactly, so small steps add up). Moves within
  /// half a voxel of where the search structure last placed the point are nudges (the point's
  /// coordinates only, VoxelHash3::nudge); a point that has gone further is moved (movePoint,
  /// or removed and inserted again where the map cannot move a point), which re-assigns the
  /// search's cells around it (tens of microseconds).
  template <class Map>
  void mergeReturns(Map& map, const MapUpdate<Vec>& u, float inlier_d2) {
    if (weights_.size() != map.points.size()) {
      weights_.assign(map.points.size(), 1);
      placed_ = map.points;
      means_ = map.points;
    }
    if (sums_.size() < map.points.size()) sums_.resize(map.points.size(), Sum::Zero());
    touched_.clear();
    for (const Vec& p : u.cloud) {
      if (!p.allFinite()) continue;
      const Nearest n = map.search.nearest(p);
      if (!n.found() || n.squared_distance > inlier_d2) continue;
      Sum& sum = sums_[static_cast<std::size_t>(n.index)];
      if (sum[Dim] == 0.0f) touched_.push_back(static_cast<std::uint32_t>(n.index));
      sum.template head<Dim>() += p;
      sum[Dim] += 1.0f;
    }
    // Descending indices: where the map cannot move a point, removePoint(k) moves the last
    // point to k, and every index still to be handled is below k, so none of them moves.
    std::sort(touched_.begin(), touched_.end(), std::greater<>());
    const float voxel2 = config_.voxel_size * config_.voxel_size;
    const float move_d2 = 0.0025f * voxel2;  // (voxel / 20)^2
    const float nudge_d2 = 0.25f * voxel2;   // (voxel / 2)^2
    constexpr bool can_nudge = requires(Map & m, std::size_t k, const Vec& p) {
      m.nudgePoint(k, p);
    };
    constexpr bool can_move = requires(Map & m, std::size_t k, const Vec& p) { m.movePoint(k, p); };
    for (const std::uint32_t k : touched_) {
      Sum& sum = sums_[k];
      const float w = static_cast<float>(weights_[k]);
      const Vec mean = (means_[k] * w + sum.template head<Dim>()) / (w + sum[Dim]);
      means_[k] = mean;
      weights_[k] = static_cast<std::uint16_t>(
          std::min<float>(w + sum[Dim], static_cast<float>(config_.merge_limit)));
      sum = Sum::Zero();
      if ((mean - map.points[k]).squaredNorm() <= move_d2) continue;
      ++moved_;
      Key key;
      if (keyOf(mean, key)) voxels_.insert(key, 0u);  // its voxel now holds a point
      if constexpr (can_nudge) {
        if ((mean - placed_[k]).squaredNorm() <= nudge_d2) {
          map.nudgePoint(k, mean);
          continue;
        }
      }
      if constexpr (can_move) {
        map.movePoint(k, mean);
        placed_[k] = mean;
      } else {
        const Vec normal = map.hasNormals() ? map.normals[k] : Vec::Zero();
        const std::uint16_t weight = weights_[k];
        map.removePoint(k);
        weights_[k] = weights_.back();
        weights_.pop_back();
        placed_[k] = placed_.back();
        placed_.pop_back();
        means_[k] = means_.back();
        means_.pop_back();
        map.insertPoint(mean, normal);
        weights_.push_back(weight);
        placed_.push_back(mean);
        means_.push_back(mean);
      }
    }
  }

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
    weights_.assign(config_.merge_limit > 0 ? map.points.size() : 0, 1);
    if (config_.merge_limit > 0) placed_ = means_ = map.points;
    Key key;
    for (const Vec& p : map.points)
      if (keyOf(p, key)) voxels_.insert(key, 0u);
    bound_ = true;
    revision_ = map.search.revision();
  }

  PointIntegrationConfig config_;
  VoxelTable<Key> voxels_;
  std::vector<std::uint8_t> selected_;  // per point of the update, reused
  // Merging (merge_limit > 0): per map point its weight, and this update's sum of returns.
  using Sum = Eigen::Matrix<float, Dim + 1, 1>;
  std::vector<std::uint16_t> weights_;
  std::vector<Vec> placed_;  // where the search structure last placed each point
  std::vector<Vec> means_;   // the mean of each point's returns (the point follows it)
  std::vector<Sum> sums_;
  std::vector<std::uint32_t> touched_;
  std::uint64_t moved_ = 0;
  bool bound_ = false;
  std::uint64_t revision_ = 0;
  std::uint64_t added_ = 0;
};

}  // namespace drl
