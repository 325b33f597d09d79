#pragma once
// Thresholds of DRL's Euclidean validator (paper section 2.4), on their own so that parameter
// aggregates can hold them without the validator.

#include <cstdint>

#include "drl/core/pose.hpp"

namespace drl {

struct ValidationConfig {
  float inlier_distance = 0.05f;  // m
  std::uint32_t min_points = 10;  // sensor points after filtering
  double min_inlier_ratio = 0.5;  // [0, 1]
  double max_inlier_rmse = 0.05;  // m
  int angular_sectors = 16;
  double min_inlier_angular_coverage = 0.0;    // [0, 1]; 0 disables
  double max_outlier_angular_dominance = 1.0;  // [0, 1]; 1 disables
  double max_correction_translation = 1.0;     // m versus the guess
  double max_correction_rotation = radians(45.0);
  double max_translation_from_last = 1e9;  // m versus the last accepted pose; huge = off
  double max_rotation_from_last = 1e9;
};

}  // namespace drl
