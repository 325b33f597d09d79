#pragma once
// Every runtime parameter of the 6 DoF pipeline in one aggregate (defaults are what
// drl_localize_3d uses on simulated Kinect frames of the ASL arena, docs/localization_6dof.md).
// Parameter files map onto it one-to-one (drl/adapters/yaml_spatial_config.hpp); designated
// initialisers work in code.

#include <cstdint>
#include <string>

#include "drl/global/orientation_search_config.hpp"
#include "drl/mapping/map_update_config.hpp"
#include "drl/pipeline/localizer_config.hpp"
#include "drl/pipeline/spatial_preprocess_config.hpp"
#include "drl/registration/icp_3d_config.hpp"

namespace drl {

enum class SpatialObjective { PointToPlane, PointToPoint };

struct SpatialMapConfig {
  // Moving-least-squares smoothing of the map file's points (thick, noisy walls of a map built
  // from depth frames), before anything else: a PCL step, applied where the map is loaded
  // through drl::pcl (drl_localize_3d; drl/adapters/pcl_mls.hpp). 0 = off.
  double mls_radius = 0.0;               // m, neighbourhood of the fit (3 - 5 x the point spacing)
  int mls_polynomial_order = 2;          // 0 = local plane, 2 = quadratic surface
  float voxel_size = 0.0f;               // m, map downsampling (after MLS); 0 = keep all
  std::uint32_t normal_neighbours = 16;  // PCA normals when the map file has none
  float search_resolution = 0.02f;       // m, voxel of the precomputed nearest-point hash
  /// The prepared map (normals, voxel hash) is cached in this file, as PlanarMapConfig::cache.
  std::string cache;
};

struct SpatialStageConfig {
  SpatialObjective objective = SpatialObjective::PointToPlane;
  Icp3Config icp;
};

struct SpatialPipelineConfig {
  SpatialPreprocessConfig preprocessing;
  SpatialMapConfig map;
  // A hand-held or flying camera at 30 Hz moves ~1 cm and ~1 deg between frames: 15 cm of
  // correspondence reach covers that at 4 m range with margin.
  SpatialStageConfig tracking{SpatialObjective::PointToPlane,
                              Icp3Config{.max_correspondence_distance = 0.15f,
                                         .max_iterations = 30,
                                         // 0.1 mm / 0.006 deg steps: far below the depth noise
                                         .translation_epsilon = 1e-4,
                                         .rotation_epsilon = 1e-4,
                                         .max_time = 0.05,
                                         .kernel = {RobustKernelType::Huber, 0.02},
                                         .min_information_ratio = 3e-3}};
  // Recovery after a rejection (paper section 4.1): wider reach, more iterations.
  SpatialStageConfig recovery{SpatialObjective::PointToPlane,
                              Icp3Config{.max_correspondence_distance = 0.25f,
                                         .max_iterations = 80,
                                         .translation_epsilon = 1e-4,
                                         .rotation_epsilon = 1e-4,
                                         .max_time = 0.1,
                                         .kernel = {RobustKernelType::Huber, 0.03}}};
  // Stage 3 while lost: orientations around the last pose (drl/global/orientation_search.hpp).
  OrientationSearchConfig reacquisition;
  LocalizerConfig localizer{
      .escalation = {},
      // The camera sees a ~57 deg wedge: angular coverage around the base says nothing here.
      .tracking_validation = {.inlier_distance = 0.04f,
                              .min_points = 100,
                              .min_inlier_ratio = 0.6,
                              .max_inlier_rmse = 0.025,
                              .max_correction_translation = 0.1,
                              .max_correction_rotation = radians(5.0)},
      .recovery_validation = {.inlier_distance = 0.04f,
                              .min_points = 100,
                              .min_inlier_ratio = 0.7,
                              .max_inlier_rmse = 0.02,
                              .max_correction_translation = 0.5,
                              .max_correction_rotation = radians(30.0)},
      .global_validation = {.inlier_distance = 0.04f,
                            .min_points = 100,
                            .min_inlier_ratio = 0.7,
                            .max_inlier_rmse = 0.02,
                            .max_correction_translation = 1e9,
                            .max_correction_rotation = 1e9},
      // Re-acquired orientations are a search step apart (several degrees): the recovery
      // registration's wider reach brings them in.
      .global_refinement = Stage::Recovery,
      .global_ranking = {},
      .map_update = {},
      .time_budget = {},
      // Measured on the simulated Kinect runs (test_spatial_tracking.cpp): the plain
      // covariance was 2.4 - 2.6 times too small on the free-fly and translation paths.
      .covariance_inflation = 2.5};
  /// Which map update a SpatialMapUpdater runs (none or point integration; paper section
  /// 2.6); how often: localizer.map_update.
  MapUpdateConfig map_update;
};

}  // namespace drl
