#pragma once
// The 6 DoF occupancy updater: the 3D counterpart of OccupancyGridUpdater, over a store of
// log-odds voxels (drl's hashed voxels, drl/mapping/occupancy_voxels.hpp, or OctoMap's OcTree
// through drl/adapters/octomap_occupancy.hpp) with OctoMap's sensor model. Each accepted
// cloud scores a hit in the voxel of each return and a miss in every voxel its ray crosses;
// a voxel is scored at most once per cloud and a hit wins over a miss (OctoMap's
// insertPointCloud with discretize). Where a voxel crosses the occupancy threshold the point
// map changes in place: the map points of a voxel that became free are removed, a voxel that
// became occupied without map points gets the return that fell in it (with a PCA normal when
// the map has normals). The cost follows the voxels the rays cross and the voxels that
// changed, never the map.
//
// The rules of the 2D updater carry over, for the same reasons (docs/map_update.md):
//  - a return within one voxel of a map point is that point seen again and scores the map
//    point's voxel (a surface on a voxel boundary would otherwise put half its returns in the
//    free voxels in front of it);
//  - a ray clears a voxel only where it passes within clear_width voxels of its centre, and
//    occupied voxels only where it crosses at most two of them in a row (seen through, not
//    grazed along a surface) and, in maps with normals, at more than 30 degrees to the
//    surface of their map points (a slanted view of a floor crosses the floor's voxels);
//  - rays stop clear_margin (at least one voxel) short of their return; returns beyond
//    max_range clear their ray up to max_range.
// The loaded map's voxels start occupied at logit(map_occupied); space the map says nothing
// about starts unknown.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/voxel_table.hpp"
#include "drl/mapping/map_update_config.hpp"
#include "drl/mapping/map_updater.hpp"
#include "drl/mapping/occupancy_voxels.hpp"
#include "drl/mapping/ray_misses.hpp"
#include "drl/mapping/registered_normal.hpp"
#include "drl/search/nearest.hpp"

namespace drl {

template <OccupancyVoxelStore Store>
class OccupancyVoxelUpdater {
 public:
  using Vec = Eigen::Vector3f;

  OccupancyVoxelUpdater() = default;
  /// `normal_radius`: neighbourhood of a new map point's PCA normal (maps with normals).
  OccupancyVoxelUpdater(Store store, const OccupancyModel& model, float normal_radius = 0.1f)
      : store_(std::move(store)), model_(model), log_odds_(model), normal_radius_(normal_radius) {
    model_.validate();
    if (!(normal_radius > 0.0f)) throw Error("map_update: normal_radius must be > 0");
    inv_res_ = 1.0 / store_.resolution();
  }

  const Store& store() const { return store_; }
  Store& store() { return store_; }
  /// Voxels that became occupied / free over all updates, and the map points added / removed.
  std::uint64_t voxelsAdded() const { return voxels_added_; }
  std::uint64_t voxelsCleared() const { return voxels_cleared_; }
  std::uint64_t pointsAdded() const { return points_added_; }
  std::uint64_t pointsRemoved() const { return points_removed_; }
  /// The voxel of a point (false beyond the key range or for a non-finite point).
  bool keyOf(const Vec& p, VoxelKey& key) const {
    return keyOfScaled(p.cast<double>() * inv_res_, key);
  }

  template <class Map>
  bool update(Map& map, const MapUpdate<Vec>& u) {
    if (inv_res_ == 0.0) throw Error("occupancy voxel updater: constructed without a store");
    bind(map);
    scored_.clear();
    cast_.clear();
    changed_.clear();
    const Eigen::Vector3d o = u.sensor_origin * inv_res_;
    if (!o.allFinite()) return false;
    const double max_range = model_.max_range > 0.0 ? model_.max_range * inv_res_ : INFINITY;
    const double margin = std::max(1.0, model_.clear_margin * inv_res_);
    const float snap2 = static_cast<float>(1.0 / (inv_res_ * inv_res_));
    // Hits first, so a voxel holding a return this cloud is not also cleared by another ray.
    for (std::size_t i = 0; i < u.cloud.size(); ++i) {
      const Vec& p = u.cloud[i];
      if (!p.allFinite() || ((p.cast<double>() * inv_res_) - o).norm() > max_range) continue;
      const Nearest near = map.search.nearest(p);
      VoxelKey key;
      const bool seen_again = near.found() && near.squared_distance <= snap2;
      if (keyOf(seen_again ? map.points[static_cast<std::size_t>(near.index)] : p, key))
        score(key, log_odds_.hit, static_cast<std::uint32_t>(i));
    }
    // One ray per voxel holding returns (OctoMap's discretize): the rays of a dense cloud
    // share their end voxels, and a ray's misses do not depend on where in its end voxel the
    // return lies, to within the clear_width test.
    for (const Vec& p : u.cloud) {
      Eigen::Vector3d e = p.cast<double>() * inv_res_;
      VoxelKey end;
      if (!keyOfScaled(e, end) || !cast_.insert(end, 0u).second) continue;
      const double range = (e - o).norm();
      if (!(range > 0.0)) continue;
      const bool beyond = range > max_range;
      if (beyond) e = o + (e - o) * (max_range / range);
      const double stop = beyond ? max_range : range - margin;
      if (stop <= 0.0) continue;
      const Eigen::Vector3d dir = (e - o) / (beyond ? max_range : range);
      detail::scoreRayMisses<3>(
          o, o + dir * stop, run_,
          [&](const VoxelKey& c) {
            return store_.state(c) == VoxelState::Occupied ? detail::RayCell::Occupied
                                                           : detail::RayCell::Other;
          },
          [&](const VoxelKey& c) { missNearCentre(c, o, dir); },
          [&](const VoxelKey& c) {
            if (!grazes(map, c, dir)) missNearCentre(c, o, dir);
          });
    }
    if (changed_.empty()) return false;
    const std::size_t before_added = points_added_, before_removed = points_removed_;
    for (const Change& c : changed_) apply(map, u, c);
    revision_ = map.search.revision();
    return points_added_ != before_added || points_removed_ != before_removed;
  }

 private:
  struct Change {
    VoxelKey key;
    std::uint32_t return_index;  // a return in the voxel (hits), or kNone (misses)
  };
  static constexpr std::uint32_t kNone = VoxelTable<VoxelKey>::kNone;

  static bool keyOfScaled(const Eigen::Vector3d& v, VoxelKey& key) {
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor(v[a]);
      if (!(std::abs(f) < 1.0e9)) return false;
      key[a] = static_cast<std::int32_t>(f);
    }
    return true;
  }

  /// Whether a ray along unit `dir` only grazes the surface of occupied voxel c: its map
  /// points' normal (the first point's, in maps with normals) is within 30 degrees of
  /// perpendicular to the ray. A depth camera sees a floor at a slant, and its rays to the far
  /// floor cross the near floor's voxels: such a crossing does not show the floor has gone.
  template <class Map>
  bool grazes(const Map& map, const VoxelKey& c, const Eigen::Vector3d& dir) const {
    if (!map.hasNormals()) return false;
    const std::uint32_t v = voxel_of_key_.find(c);
    if (v == kNone || heads_[v] < 0) return false;
    const Vec& n = map.normals[static_cast<std::size_t>(heads_[v])];
    return std::abs(n.cast<double>().dot(dir)) < 0.5;  // sin(30 degrees)
  }

  /// A miss for voxel c when the ray (from o along unit dir, in voxels) passes within
  /// clear_width of its centre.
  void missNearCentre(const VoxelKey& c, const Eigen::Vector3d& o, const Eigen::Vector3d& dir) {
    const Eigen::Vector3d to_centre = c.cast<double>().array() + 0.5 - o.array();
    if (dir.cross(to_centre).norm() <= model_.clear_width) score(c, log_odds_.miss, kNone);
  }

  /// One score per voxel per cloud; a voxel whose state flips is queued for apply().
  void score(const VoxelKey& key, float delta, std::uint32_t return_index) {
    if (!scored_.insert(key, 0u).second) return;
    const VoxelState before = store_.state(key);
    const VoxelState after = store_.add(key, delta);
    const bool was = before == VoxelState::Occupied, is = after == VoxelState::Occupied;
    if (was != is) changed_.push_back({key, return_index});
  }

  /// The map points of every voxel (lists threaded through next_), and the voxels of the map
  /// seeded occupied in the store; once per map, again when the map was replaced.
  template <class Map>
  void bind(const Map& map) {
    if (bound_ && map.search.revision() == revision_) return;
    voxel_of_key_.clear();
    heads_.clear();
    next_.assign(map.points.size(), -1);
    voxel_of_point_.assign(map.points.size(), kNone);
    for (std::size_t k = 0; k < map.points.size(); ++k) {
      VoxelKey key;
      if (!keyOf(map.points[k], key)) continue;
      link(static_cast<std::int32_t>(k), key);
      if (store_.state(key) != VoxelState::Occupied) store_.seedOccupied(key);
    }
    bound_ = true;
    revision_ = map.search.revision();
  }

  void link(std::int32_t k, const VoxelKey& key) {
    const auto [v, inserted] = voxel_of_key_.insert(key, static_cast<std::uint32_t>(heads_.size()));
    if (inserted) heads_.push_back(-1);
    next_[static_cast<std::size_t>(k)] = heads_[v];
    heads_[v] = k;
    voxel_of_point_[static_cast<std::size_t>(k)] = v;
  }

  /// Replaces `from` by `to` in voxel v's list.
  void relink(std::uint32_t v, std::int32_t from, std::int32_t to) {
    std::int32_t* at = &heads_[v];
    while (*at != from) at = &next_[static_cast<std::size_t>(*at)];
    *at = to;
  }

  template <class Map>
  void removeMapPoint(Map& map, std::int32_t k) {
    const auto ku = static_cast<std::size_t>(k);
    relink(voxel_of_point_[ku], k, next_[ku]);  // unlink k
    const auto last = static_cast<std::int32_t>(map.points.size() - 1);
    if (k != last) {  // removePoint moves the last point to index k: its list entry follows
      const auto lu = static_cast<std::size_t>(last);
      if (voxel_of_point_[lu] != kNone) relink(voxel_of_point_[lu], last, k);
      next_[ku] = next_[lu];
      voxel_of_point_[ku] = voxel_of_point_[lu];
    }
    next_.pop_back();
    voxel_of_point_.pop_back();
    map.removePoint(ku);
    ++points_removed_;
  }

  template <class Map>
  void apply(Map& map, const MapUpdate<Vec>& u, const Change& c) {
    const std::uint32_t v = voxel_of_key_.find(c.key);
    if (store_.state(c.key) != VoxelState::Occupied) {
      ++voxels_cleared_;
      if (v == kNone) return;
      while (heads_[v] >= 0) removeMapPoint(map, heads_[v]);
      return;
    }
    ++voxels_added_;
    if ((v != kNone && heads_[v] >= 0) || c.return_index == kNone) return;
    const Vec& p = u.cloud[c.return_index];
    Vec normal = Vec::Zero();
    if (map.hasNormals()) {
      normal = registeredPointNormal<3>(u, p, normal_radius_);
      if (normal == Vec::Zero()) return;  // as the point integration: no point without normal
    }
    const auto k = static_cast<std::int32_t>(map.points.size());
    map.insertPoint(p, normal);
    next_.push_back(-1);
    voxel_of_point_.push_back(kNone);
    link(k, c.key);
    ++points_added_;
  }

  Store store_;
  OccupancyModel model_;
  LogOddsModel log_odds_;
  float normal_radius_ = 0.1f;
  double inv_res_ = 0.0;
  VoxelTable<VoxelKey> scored_;                // voxels scored this cloud (cleared in O(1))
  VoxelTable<VoxelKey> cast_;                  // end voxels whose ray was cast this cloud
  std::vector<Change> changed_;                // voxels that crossed the threshold this cloud
  std::vector<VoxelKey> run_;                  // occupied voxels in a row along the current ray
  VoxelTable<VoxelKey> voxel_of_key_;          // voxel with map points -> index into heads_
  std::vector<std::int32_t> heads_;            // first map point of each voxel, or -1
  std::vector<std::int32_t> next_;             // per map point: the next point of its voxel, or -1
  std::vector<std::uint32_t> voxel_of_point_;  // per map point: its voxel, or kNone
  bool bound_ = false;
  std::uint64_t revision_ = 0;
  std::uint64_t voxels_added_ = 0, voxels_cleared_ = 0, points_added_ = 0, points_removed_ = 0;
};

}  // namespace drl
