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
  // Free-space consistency (drl/validation/free_space_check.hpp): the fraction of checked
  // beams that see through the map into space it does not hold (or all, from a sensor on the
  // map) may be at most this; 1 disables.
  double max_free_space_violation_ratio = 1.0;  // [0, 1]
  // ... and of beams passing mapped structure before their end at all (also those ending on
  // the map behind it: a removed object does that, so only a static world sets this).
  double max_free_space_crossing_ratio = 1.0;  // [0, 1]; 1 disables
  std::uint32_t free_space_beams = 64;         // beams checked per validation; 0 disables
  float free_space_clearance = 0.0f;  // m a beam must keep from map points; 0 = inlier_distance / 2
  float free_space_end_margin = 0.0f;  // m before the end point not checked; 0 = 2 inlier_distance
};

}  // namespace drl
