#pragma once
// Parameters of the map update (paper section 2.6): which updater, how often it runs and its
// sensor model. The occupancy defaults are DRL's OctoMap configuration (hit 0.6, miss 0.45,
// clamping 0.07 / 0.99, occupancy threshold 0.7; docs/map_update.md), the integration
// defaults DRL's 3D SLAM configuration (inliers are points within 0.05 m of the map).

#include <cmath>
#include <cstdint>
#include <string>

#include "drl/core/enum_names.hpp"
#include "drl/core/error.hpp"

namespace drl {

enum class MapUpdateMode { None, PointsFull, PointsInliers, PointsOutliers, Occupancy };

/// The modes' names in parameter files and on the command line (drl_localize --map-update).
inline constexpr EnumName<MapUpdateMode> kMapUpdateModeNames[] = {
    {MapUpdateMode::None, "none"},
    {MapUpdateMode::PointsFull, "points-full"},
    {MapUpdateMode::PointsInliers, "points-inliers"},
    {MapUpdateMode::PointsOutliers, "points-outliers"},
    {MapUpdateMode::Occupancy, "occupancy"},
};

inline const char* mapUpdateModeName(MapUpdateMode m) {
  return enumName(m, kMapUpdateModeNames, "unknown");
}

/// At most one map update per min_interval seconds, and only after the robot moved at least
/// min_translation (m) or turned min_rotation (rad) since the last one (0: no limit).
struct MapUpdateThrottle {
  double min_interval = 0.0;
  double min_translation = 0.0;
  double min_rotation = 0.0;

  void validate() const {
    if (!(min_interval >= 0.0) || !(min_translation >= 0.0) || !(min_rotation >= 0.0))
      throw Error("map_update: throttle values must be >= 0");
  }
};

/// Point integration (DRL's FullIntegration / InliersIntegration / OutliersIntegration): the
/// registered points are added to the map, at most one per voxel of voxel_size, so driving the
/// same place again does not grow the map.
struct PointIntegrationConfig {
  MapUpdateMode mode = MapUpdateMode::PointsOutliers;
  float voxel_size = 0.02f;       // m, de-duplication voxel
  float inlier_distance = 0.05f;  // m, a point nearer than this to the map is an inlier
  float normal_radius = 0.10f;    // m, neighbourhood of a new point's normal (maps with normals)
  /// 0: off (DRL's integration: a point stays where its first return put it). > 0: returns
  /// within inlier_distance of a map point are averaged into it, up to this many (SLAM maps
  /// converge to the surface under range noise; a surveyed map would take the sensor's noise).
  std::uint32_t merge_limit = 0;

  void validate() const {
    if (mode == MapUpdateMode::None || mode == MapUpdateMode::Occupancy)
      throw Error("map_update: point integration needs mode points-full, -inliers or -outliers");
    if (!(voxel_size > 0.0f) || !std::isfinite(voxel_size))
      throw Error("map_update: voxel_size must be > 0");
    if (!(inlier_distance > 0.0f)) throw Error("map_update: inlier_distance must be > 0");
    if (!(normal_radius > 0.0f)) throw Error("map_update: normal_radius must be > 0");
    if (merge_limit > 65535) throw Error("map_update: merge_limit must be <= 65535");
  }
};

/// How a 6 DoF occupancy update scores the voxels of a ray (OccupancyVoxelUpdater).
///  - Drl (default): the rules that keep static geometry during localization
///    (docs/map_update.md): a return near a map point scores that point's voxel, a ray clears
///    voxels only within clear_width of their centre and clear_margin short of its return,
///    occupied voxels only in runs of at most two and not where it grazes their surface.
///  - OctoMap: exactly OcTree::insertPointCloud with discretize (OctoMap 1.9,
///    OccupancyOcTreeBase::computeUpdate): one ray to the centre of each voxel holding returns,
///    every voxel it crosses before that voxel scored a miss, a hit wins over a miss, returns
///    beyond max_range clear their ray up to max_range; clear_width and clear_margin do not
///    apply. The map it builds is OctoMap's (bench_map_update and test_octomap_agreement
///    compare them voxel by voxel), for users who want octomap_server's map from drl's store.
enum class RayRules { Drl, OctoMap };

inline constexpr EnumName<RayRules> kRayRulesNames[] = {
    {RayRules::Drl, "drl"},
    {RayRules::OctoMap, "octomap"},
};

/// The occupancy sensor model of OctoMap (Hornung et al. 2013, section 3.1): each return
/// raises its cell's log-odds by logit(hit), each cell its ray crosses lowers it by
/// logit(miss), clamped to [logit(clamp_min), logit(clamp_max)]; occupied at and above
/// logit(occupied_threshold). Cells of a loaded map start at logit(map_occupied) /
/// logit(map_free); unknown cells at 0.
struct OccupancyModel {
  double hit = 0.6;
  double miss = 0.45;
  double clamp_min = 0.07;
  double clamp_max = 0.99;
  double occupied_threshold = 0.7;
  double map_occupied = 0.75;  // a loaded map's occupied cells: cleared after 2 misses
  double map_free = 0.3;       // its free cells: occupied after 5 hits
  double max_range = 0.0;      // m, returns further away clear their ray only (0: no limit)
  double clear_margin = 0.0;   // m, cells this close to the return are not cleared (0: one cell)
  double clear_width = 0.5;    // cells: a ray clears a cell it passes this close to the centre
  double resolution = 0.05;    // m, 6 DoF occupancy voxels (3 DoF uses the map's grid cells)
  RayRules ray_rules = RayRules::Drl;  // 6 DoF: how rays score their voxels (see RayRules)
  bool grow = false;                   // 3 DoF: extend the grid where rays leave it (SLAM: always)
  // 3 DoF: a beam with no return clears its ray this far (m; capped by max_range); 0 = they
  // clear nothing. Off by default: a laser also returns nothing from black or mirroring
  // surfaces, and a short range here keeps such a miss from clearing far-away walls.
  double no_return_range = 0.0;

  static double logit(double p) { return std::log(p / (1.0 - p)); }

  void validate() const {
    auto probability = [](double p, const char* key) {
      if (!(p > 0.0 && p < 1.0))
        throw Error(std::string("map_update: ") + key + " must be a probability in (0, 1)");
    };
    probability(hit, "hit");
    probability(miss, "miss");
    probability(clamp_min, "clamp_min");
    probability(clamp_max, "clamp_max");
    probability(occupied_threshold, "occupied_threshold");
    probability(map_occupied, "map_occupied");
    probability(map_free, "map_free");
    if (!(hit > 0.5)) throw Error("map_update: hit must be > 0.5 (a return is evidence)");
    if (!(miss < 0.5)) throw Error("map_update: miss must be < 0.5");
    if (!(clamp_min < occupied_threshold && occupied_threshold < clamp_max))
      throw Error("map_update: need clamp_min < occupied_threshold < clamp_max");
    if (!(max_range >= 0.0) || !(clear_margin >= 0.0))
      throw Error("map_update: max_range and clear_margin must be >= 0");
    if (!(no_return_range >= 0.0) || !std::isfinite(no_return_range))
      throw Error(
          "map_update: no_return_range must be >= 0 (0: beams with no return clear "
          "nothing)");
    if (!(clear_width > 0.0 && clear_width <= 0.75))
      throw Error("map_update: clear_width must be in (0, 0.75] cells");
    if (!(resolution > 0.0 && resolution < 1.0e3))
      throw Error("map_update: resolution must be in (0, 1000) m");
  }
};

/// The map update of a ready-made pipeline, chosen at run time (the parameter files'
/// map_update section; how often it runs is LocalizerConfig::map_update). `points.mode` is
/// taken from `mode` when that is one of the point-integration modes.
struct MapUpdateConfig {
  MapUpdateMode mode = MapUpdateMode::None;
  OccupancyModel occupancy;
  PointIntegrationConfig points;
  double slam_resolution = 0.01;  // m, cells of the grid a 3 DoF SLAM run builds

  /// The point integration's parameters with this mode (a point mode, or validate() throws).
  PointIntegrationConfig pointIntegration() const {
    PointIntegrationConfig p = points;
    p.mode = mode;
    return p;
  }

  void validate() const {
    if (!(slam_resolution > 0.0 && slam_resolution < 1.0e3))
      throw Error("map_update: slam_resolution must be in (0, 1000) m");
    // Checked in every mode, so a bad value is refused before a mode that uses it is chosen.
    if (points.merge_limit > 65535) throw Error("map_update: merge_limit must be <= 65535");
    if (mode == MapUpdateMode::Occupancy) occupancy.validate();
    if (mode != MapUpdateMode::None && mode != MapUpdateMode::Occupancy)
      pointIntegration().validate();
  }
};

}  // namespace drl
