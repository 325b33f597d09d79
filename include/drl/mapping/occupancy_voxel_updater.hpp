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
// With ray_rules drl (the default) the rules of the 2D updater carry over, for the same
// reasons (docs/map_update.md):
//  - a return within one voxel of a map point is that point seen again and scores the map
//    point's voxel (a surface on a voxel boundary would otherwise put half its returns in the
//    free voxels in front of it);
//  - a ray clears a voxel only where it passes within clear_width voxels of its centre, and
//    occupied voxels only where it crosses at most two of them in a row (seen through, not
//    grazed along a surface) and, in maps with normals, at more than 30 degrees to the
//    surface of their map points (a slanted view of a floor crosses the floor's voxels);
//  - rays stop clear_margin (at least one voxel) short of their return; returns beyond
//    max_range clear their ray up to max_range.
// With ray_rules octomap none of these apply: the voxels are scored exactly as OctoMap's
// insertPointCloud with discretize scores them (scoreOctoMapRules), for the map octomap_server
// would build. integrate() scores a cloud into the store alone, with no point map.
// The loaded map's voxels start occupied at logit(map_occupied); space the map says nothing
// about starts unknown.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/voxel_mark_set.hpp"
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

  /// Scores one cloud into the store alone, with no localization map to keep in step (a voxel
  /// map built for its own sake, as with OcTree::insertPointCloud): u.cloud in the store's
  /// frame, from u.sensor_origin. RayRules::Drl's rules that look at the map (a return near a
  /// map point, a ray grazing a map surface) have none to look at. Returns the number of
  /// voxels whose occupied / not-occupied state changed.
  std::size_t integrate(const MapUpdate<Vec>& u) {
    if (inv_res_ == 0.0) throw Error("occupancy voxel updater: constructed without a store");
    const NoMap none;
    if (!scoreCloud(none, u)) return 0;
    for (const Change& c : changed_)
      ++(store_.state(c.key) == VoxelState::Occupied ? voxels_added_ : voxels_cleared_);
    return changed_.size();
  }

  /// Scores one accepted cloud (u.cloud in the map frame) and changes the map's points where
  /// voxels crossed the occupancy threshold; true when the map's points changed.
  template <class Map>
  bool update(Map& map, const MapUpdate<Vec>& u) {
    if (inv_res_ == 0.0) throw Error("occupancy voxel updater: constructed without a store");
    bind(map);
    if (!scoreCloud(map, u)) return false;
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
  /// keys_ of a point with no voxel (never a voxel: keyOfScaled stays within +-1e9).
  inline static const VoxelKey kNoKey =
      VoxelKey::Constant(std::numeric_limits<std::int32_t>::min());

  /// The map of integrate(): no points, no normals, nothing near any return.
  struct NoMap {
    struct Search {
      Nearest nearest(const Vec&) const { return {}; }
    } search;
    std::vector<Vec> points, normals;
    bool hasNormals() const { return false; }
  };

  /// Scores the voxels of one cloud (each at most once) and collects those whose state
  /// changed in changed_; false when the sensor origin is not finite or nothing changed.
  template <class Map>
  bool scoreCloud(const Map& map, const MapUpdate<Vec>& u) {
    changed_.clear();
    const Eigen::Vector3d o = u.sensor_origin * inv_res_;
    if (!o.allFinite()) return false;
    resetMarks(u, o);
    const double max_range = model_.max_range > 0.0 ? model_.max_range * inv_res_ : INFINITY;
    if (model_.ray_rules == RayRules::OctoMap)
      scoreOctoMapRules(u, o, max_range);
    else
      scoreDrlRules(map, u, o, max_range);
    return !changed_.empty();
  }

  /// Computes the voxel of each return (keys_) and empties the voxel marks of this cloud for
  /// the box of the sensor origin and the returns, one voxel wider on each side (drl's rules
  /// score a return near a map point in that point's voxel, at most one voxel away): every
  /// voxel a ray crosses or ends in lies in it. Dense bits when clearing the box costs at most
  /// two words per return (VoxelMarkSet), hashed blocks otherwise.
  void resetMarks(const MapUpdate<Vec>& u, const Eigen::Vector3d& o) {
    VoxelKey key;
    const bool boxed = keyOfScaled(o, key);  // false only for a sensor ~1e9 voxels out: no box
    VoxelKey lo = key, hi = key;
    keys_.resize(u.cloud.size());  // grows to the largest cloud, then reused
    for (std::size_t i = 0; i < u.cloud.size(); ++i) {
      if (!keyOf(u.cloud[i], key)) {
        keys_[i] = kNoKey;
        continue;
      }
      keys_[i] = key;
      lo = lo.cwiseMin(key);
      hi = hi.cwiseMax(key);
    }
    // (Keys stay within +-1e9, so the box one voxel wider does not overflow.)
    const std::size_t words = 4096 + 2 * u.cloud.size();
    VoxelMarkSet* marks[] = {&scored_, &cast_, &classified_, &occupied_};
    // classified_ and occupied_ serve drl's rules only.
    for (VoxelMarkSet* m : std::span(marks, model_.ray_rules == RayRules::OctoMap ? 2 : 4)) {
      if (boxed)
        m->reset(lo.array() - 1, hi.array() + 1, words);
      else
        m->clear();
    }
  }

  /// RayRules::Drl (the rules in the header comment). `o` and `max_range` in voxel units.
  template <class Map>
  void scoreDrlRules(const Map& map, const MapUpdate<Vec>& u, const Eigen::Vector3d& o,
                     double max_range) {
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
    for (std::size_t i = 0; i < u.cloud.size(); ++i) {
      const VoxelKey& end = keys_[i];
      if (end == kNoKey || !cast_.insert(end)) continue;
      Eigen::Vector3d e = u.cloud[i].cast<double>() * inv_res_;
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
            return occupiedNow(c) ? detail::RayCell::Occupied : detail::RayCell::Other;
          },
          [&](const VoxelKey& c) { missNearCentre(c, o, dir); },
          [&](const VoxelKey& c) {
            if (!grazes(map, c, dir)) missNearCentre(c, o, dir);
          });
    }
  }

  /// RayRules::OctoMap: OcTree::insertPointCloud with discretize, step for step
  /// (OccupancyOcTreeBase::computeDiscreteUpdate and computeUpdate, OcTreeBaseImpl::
  /// computeRayKeys): the returns are replaced by the centres of their voxels, each centre
  /// within max_range is a hit, the ray to it (cut at max_range beyond) misses every voxel
  /// it crosses from the origin's up to, not including, the one it ends in; hits win.
  void scoreOctoMapRules(const MapUpdate<Vec>& u, const Eigen::Vector3d& o, double max_range) {
    ends_.clear();
    for (std::size_t i = 0; i < u.cloud.size(); ++i) {
      const VoxelKey& end = keys_[i];
      if (end == kNoKey || !cast_.insert(end)) continue;
      ends_.push_back(end);
      if ((end.cast<double>().array() + 0.5 - o.array()).matrix().norm() <= max_range)
        score(end, log_odds_.hit, static_cast<std::uint32_t>(i));
    }
    for (const VoxelKey& end : ends_) {
      Eigen::Vector3d e = end.cast<double>().array() + 0.5;
      const double range = (e - o).norm();
      if (range > max_range) e = o + (e - o) * (max_range / range);
      detail::traverseRay<3>(o, e, [&](const VoxelKey& c) {
        score(c, log_odds_.miss, kNone);
        return true;
      });
    }
  }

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
  /// clear_width of its centre. Inlined, and a voxel scored already this cloud is passed over
  /// before the distance is computed: most voxels a ray crosses were scored by earlier rays.
  [[gnu::always_inline]] void missNearCentre(const VoxelKey& c, const Eigen::Vector3d& o,
                                             const Eigen::Vector3d& dir) {
    if (scored_.contains(c)) return;
    const Eigen::Vector3d to_centre = c.cast<double>().array() + 0.5 - o.array();
    if (dir.cross(to_centre).squaredNorm() <= model_.clear_width * model_.clear_width)
      score(c, log_odds_.miss, kNone);
  }

  /// Whether voxel c is occupied in the store now. The rays of a cloud ask this for every
  /// voxel they cross, most voxels many times: the store is asked once per voxel and cloud,
  /// the answer kept in classified_ / occupied_, which score() keeps in step.
  bool occupiedNow(const VoxelKey& c) {
    if (!classified_.insert(c)) return occupied_.contains(c);
    const bool occupied = store_.state(c) == VoxelState::Occupied;
    if (occupied) occupied_.insert(c);
    return occupied;
  }

  /// One score per voxel per cloud; a voxel whose state flips is queued for apply(). Inlined
  /// (it runs for every voxel a ray crosses, and most were scored already), the first score
  /// of a voxel out of line.
  [[gnu::always_inline]] void score(const VoxelKey& key, float delta, std::uint32_t return_index) {
    if (scored_.insert(key)) scoreFirst(key, delta, return_index);
  }
  void scoreFirst(const VoxelKey& key, float delta, std::uint32_t return_index) {
    const VoxelTransition t = store_.score(key, delta);
    if (classified_.contains(key)) {
      if (t.after == VoxelState::Occupied)
        occupied_.insert(key);
      else
        occupied_.erase(key);
    }
    if ((t.before == VoxelState::Occupied) != (t.after == VoxelState::Occupied))
      changed_.push_back({key, return_index});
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
  VoxelMarkSet scored_;                        // voxels scored this cloud (cleared in O(1))
  VoxelMarkSet cast_;                          // end voxels whose ray was cast this cloud
  VoxelMarkSet classified_, occupied_;         // Drl rules: voxels whose state was asked, occupied
  std::vector<Change> changed_;                // voxels that crossed the threshold this cloud
  std::vector<VoxelKey> run_;                  // occupied voxels in a row along the current ray
  std::vector<VoxelKey> ends_;                 // end voxels of this cloud's rays (OctoMap rules)
  std::vector<VoxelKey> keys_;                 // the voxel of each point of the cloud, or kNoKey
  VoxelTable<VoxelKey> voxel_of_key_;          // voxel with map points -> index into heads_
  std::vector<std::int32_t> heads_;            // first map point of each voxel, or -1
  std::vector<std::int32_t> next_;             // per map point: the next point of its voxel, or -1
  std::vector<std::uint32_t> voxel_of_point_;  // per map point: its voxel, or kNone
  bool bound_ = false;
  std::uint64_t revision_ = 0;
  std::uint64_t voxels_added_ = 0, voxels_cleared_ = 0, points_added_ = 0, points_removed_ = 0;
};

}  // namespace drl
