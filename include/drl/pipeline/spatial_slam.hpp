#pragma once
// 6 DoF SLAM (DRL's SLAM mode, paper section 2.6): with no map, the first cloud becomes the
// map and every accepted cloud after it is integrated by the map updater (point integration,
// or occupancy voxels). startSpatialSlam makes the ready-made 6 DoF localizer from the first
// cloud: the cloud preprocessed as every cloud will be (stride, range, sensor transform, crop,
// voxel centroids) but without the random sample, so the seed map keeps every voxel the
// camera saw, then placed at the start pose. The localizer then tracks against that map and
// the updater grows it as the camera explores. With a start pose from the user (drl_localize_3d
// --slam --initial-pose) the built map is anchored in that frame, so a SLAM run compares
// directly with a known map and its ground truth. There is no loop closure: drift accumulates
// and is measured (docs/map_update.md).

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "drl/core/cloud_traits.hpp"
#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/core/pose.hpp"
#include "drl/filters/voxel_grid.hpp"
#include "drl/mapping/map_update_config.hpp"
#include "drl/pipeline/spatial_localizer.hpp"
#include "drl/pipeline/spatial_pipeline_config.hpp"
#include "drl/pipeline/spatial_preprocessor.hpp"

namespace drl {

/// The seed map's points: `base_points` (a cloud in the base frame, as the Localizer is given
/// it after preprocessing) moved to the map by `start`, one centroid per voxel of `voxel_size`
/// (the point integration's de-duplication voxel, so the updater adds nothing where the seed
/// already has a point). Throws drl::Error when fewer than `min_points` finite points remain:
/// a map of a few points gives no usable normals and no constrained registration.
inline PointCloud slamSeedCloud(std::span<const Eigen::Vector3f> base_points, const Pose3& start,
                                float voxel_size, std::size_t min_points = 100) {
  if (!(voxel_size > 0.0f) || !std::isfinite(voxel_size))
    throw Error("slam: the map's voxel size must be > 0");
  if (!isFinite(start)) throw Error("slam: the start pose must be finite");
  const Eigen::Matrix3f R = start.linear().cast<float>();
  const Eigen::Vector3f t = start.translation().cast<float>();
  std::vector<Eigen::Vector3f> placed;
  placed.reserve(base_points.size());
  for (const Eigen::Vector3f& p : base_points)
    if (p.allFinite()) placed.push_back(R * p + t);
  PointCloud seed;
  VoxelGrid<3>(voxel_size).filter(placed, seed.points);
  if (seed.points.size() < min_points)
    throw Error("slam: the first cloud has " + std::to_string(seed.points.size()) +
                " voxels with returns (need " + std::to_string(min_points) +
                ") to start a map from");
  return seed;
}

/// The ready-made 6 DoF localizer L (makeSpatialLocalizer's types; its MapUpdater must be
/// SpatialMapUpdater or PointIntegration<3>, which c.map_update configures) started from
/// `first_cloud` (in the sensor frame, `sensor_in_base` its pose on the base) at `start`,
/// stamped `stamp`. c.map_update.mode must add points to the map (points-* or occupancy);
/// c.map.cache is ignored (nothing to cache: the map is new). Hand `first_cloud` to update()
/// as well: tracking against its own seed confirms the start and begins the run.
template <class L, Cloud C>
L startSpatialSlam(const C& first_cloud, const Pose3& sensor_in_base, const Pose3& start,
                   double stamp, SpatialPipelineConfig c) {
  if (c.map_update.mode == MapUpdateMode::None)
    throw Error(
        "slam: map_update.mode is none; SLAM builds the map with points-outliers (DRL's "
        "SLAM), points-full, points-inliers or occupancy");
  c.map_update.validate();
  c.map.cache.clear();
  SpatialPreprocessConfig seed_preprocessing = c.preprocessing;
  seed_preprocessing.max_points = std::numeric_limits<std::uint32_t>::max();
  SpatialPreprocessor preprocess(seed_preprocessing);
  preprocess.setSensorPose(sensor_in_base);
  std::vector<Eigen::Vector3f> base_points;
  preprocess.apply(first_cloud, base_points);
  const float voxel = c.map_update.mode == MapUpdateMode::Occupancy
                          ? static_cast<float>(c.map_update.occupancy.resolution)
                          : c.map_update.points.voxel_size;
  L localizer = makeSpatialLocalizer<L>(slamSeedCloud(base_points, start, voxel), c);
  localizer.preprocess.setSensorPose(sensor_in_base);
  localizer.setPose(start, stamp);
  return localizer;
}

}  // namespace drl
