#pragma once
// Thresholds of DRL's Euclidean validator (paper section 2.4), on their own so that parameter
// aggregates can hold them without the validator.

#include <cstdint>

#include "drl/core/error.hpp"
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

  /// Throws drl::Error naming the first value out of its range.
  void validate() const {
    auto fraction = [](double x) { return x >= 0.0 && x <= 1.0; };
    auto check = [](bool ok, const char* what) {
      if (!ok) throw Error(what);
    };
    check(inlier_distance > 0.0f, "inlier_distance: must be positive");
    check(fraction(min_inlier_ratio), "min_inlier_ratio: must be in [0, 1]");
    check(max_inlier_rmse >= 0.0, "max_inlier_rmse: must not be negative");
    check(angular_sectors >= 1 && angular_sectors <= 64, "angular_sectors: must be in [1, 64]");
    check(fraction(min_inlier_angular_coverage), "min_inlier_angular_coverage: must be in [0, 1]");
    check(fraction(max_outlier_angular_dominance),
          "max_outlier_angular_dominance: must be in [0, 1]");
    check(max_correction_translation >= 0.0 && max_correction_rotation >= 0.0 &&
              max_translation_from_last >= 0.0 && max_rotation_from_last >= 0.0,
          "max_correction_* and max_*_from_last: must not be negative");
    check(fraction(max_free_space_violation_ratio),
          "max_free_space_violation_ratio: must be in [0, 1]");
    check(fraction(max_free_space_crossing_ratio),
          "max_free_space_crossing_ratio: must be in [0, 1]");
    check(free_space_clearance >= 0.0f && free_space_end_margin >= 0.0f,
          "free_space_clearance, free_space_end_margin: must not be negative (0 = default)");
  }
};

}  // namespace drl
