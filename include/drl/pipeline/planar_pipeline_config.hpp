#pragma once
// Every runtime parameter of the 3 DoF pipeline in one aggregate (defaults are what
// drl_localize uses on the Jarvis recording). Parameter files map onto it one-to-one
// (drl/adapters/yaml_config.hpp); designated initialisers work in code.

#include <cstdint>
#include <string>

#include "drl/global/branch_and_bound_config.hpp"
#include "drl/mapping/map_update_config.hpp"
#include "drl/pipeline/localizer_config.hpp"
#include "drl/registration/icp_2d_config.hpp"
#include "drl/sensors/scan_assembly_config.hpp"

namespace drl {

enum class PlanarObjective { PointToLine, PointToPoint };

struct PlanarPreprocessConfig {
  float min_range = 0.0f;
  float max_range = 1e9f;
  float voxel_size = 0.02f;
  std::uint32_t max_points = 500;
  std::uint64_t seed = 42;
};

struct PlanarMapConfig {
  double normal_radius = 0.05;      // m, PCA neighbourhood for the grid map's line normals
  float lookup_resolution = 0.01f;  // m, cell of the precomputed nearest-neighbour grid
  /// A map whose occupied cells are more than this fraction of its known cells is refused
  /// (an inverted map; drl/validation/grid_map_sanity.hpp); 1 = no check.
  double max_occupied_fraction = 0.5;
  /// The prepared map (normals, lookup grid) is cached in this file (drl/pipeline/map_cache.hpp).
  /// The library caches only at a path; "" and "none" keep it in memory. The programs resolve
  /// it against their map file first (mapCachePath): "" = next to the map, "none" = no cache.
  std::string cache;
};

struct PlanarStageConfig {
  PlanarObjective objective = PlanarObjective::PointToLine;
  Icp2Config icp;
};

/// The global stage (paper section 2.3): what finds the pose with no prior, and after loss.
enum class PlanarGlobalMethod {
  None,            // no global stage: an initial pose is required, a lost robot stays lost
  BranchAndBound,  // correlative search over the grid (drl/global/branch_and_bound_2d.hpp)
  Features,        // keypoints + descriptors + RANSAC (drl/adapters/pcl_feature_global.hpp)
};

struct PlanarGlobalConfig {
  PlanarGlobalMethod method = PlanarGlobalMethod::BranchAndBound;
  BranchAndBoundConfig branch_and_bound;
  /// Features: the map's keypoints and descriptors are cached in this file; "" = next to the
  /// map (MAP.yaml -> MAP.features). Set "none" to keep them in memory only.
  std::string feature_cache;
};

/// The Localizer's defaults with the free-space check on in every stage (at most 15 % of the
/// checked beams through occupied map space; drl/validation/free_space_check.hpp): against a
/// dense, inverted or foreign grid a wrong pose passes the inlier checks, not this one.
inline LocalizerConfig planarLocalizerDefaults() {
  LocalizerConfig c;
  for (ValidationConfig* v : {&c.tracking_validation, &c.recovery_validation, &c.global_validation})
    v->max_free_space_violation_ratio = 0.15;
  // Measured on the simulated laser runs (test_simulated_tracking.cpp): the plain covariance
  // was 3.8 - 4.2 times too small (mean NEES 11.5 - 12.5 where 3 is consistent).
  c.covariance_inflation = 4.0;
  return c;
}

struct PlanarPipelineConfig {
  ScanAssemblyConfig assembly;
  PlanarPreprocessConfig preprocessing;
  PlanarMapConfig map;
  PlanarStageConfig tracking{PlanarObjective::PointToLine,
                             Icp2Config{.max_correspondence_distance = 0.3f, .max_iterations = 30}};
  // The paper's recovery: a wider search, more iterations, a longer time limit (section 4.1).
  PlanarStageConfig recovery{
      PlanarObjective::PointToPoint,
      Icp2Config{.max_correspondence_distance = 1.5f, .max_iterations = 150, .max_time = 0.2}};
  LocalizerConfig localizer = planarLocalizerDefaults();
  PlanarGlobalConfig global;
  /// Which map update a PlanarMapUpdater runs, and the occupancy model of an
  /// OccupancyGridUpdater (paper section 2.6); how often: localizer.map_update.
  MapUpdateConfig map_update;
};

}  // namespace drl
