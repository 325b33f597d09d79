#pragma once
// Parameters of the fused 6 DoF preprocessing pass (drl/pipeline/spatial_preprocessor.hpp).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "drl/core/error.hpp"

namespace drl {

struct SpatialPreprocessConfig {
  float min_range = 0.0f;  // m, distance from the sensor origin (sensor frame)
  float max_range = 1e9f;
  /// Keep every stride-th input point before anything else (1 = all). Pick it coprime with
  /// the image width (e.g. 3, 7) so successive rows do not keep the same columns.
  std::uint32_t stride = 5;
  bool crop = false;           // crop box in the base frame (after the sensor transform)
  bool crop_negative = false;  // true: drop the points inside the box (e.g. the robot body)
  Eigen::Vector3f crop_min = Eigen::Vector3f::Constant(-1e9f);
  Eigen::Vector3f crop_max = Eigen::Vector3f::Constant(1e9f);
  float voxel_size = 0.04f;         // m
  std::uint32_t max_points = 2000;  // random sample of the voxel centroids
  std::uint64_t seed = 42;

  void validate() const {
    if (!(voxel_size > 0.0f) || !std::isfinite(voxel_size))
      throw Error("spatial preprocessing: voxel_size must be positive");
    if (stride == 0) throw Error("spatial preprocessing: stride must be >= 1");
    if (max_points == 0) throw Error("spatial preprocessing: max_points must be >= 1");
    if (!(min_range >= 0.0f) || !(max_range >= min_range))
      throw Error("spatial preprocessing: need 0 <= min_range <= max_range");
    if (crop && !(crop_min.array() <= crop_max.array()).all())
      throw Error("spatial preprocessing: crop_min must be <= crop_max on every axis");
  }
};

}  // namespace drl
