#pragma once
// Checks shared by the parameter-file tests of both pipelines (test_config, test_spatial_pipeline).

#include <catch2/catch.hpp>
#include <string>

namespace drl::test {

/// Loads a documented default file over a configuration whose shared keys (tracking,
/// recovery, their validations, escalation, preprocessing) are deliberately off their
/// defaults, so every one of those keys in the file must be read, and checks them.
template <class Config, class Load>
Config checkSharedDefaults(const std::string& file, Config loaded, Load load) {
  loaded.tracking.icp.max_correspondence_distance = 9.0f;
  loaded.preprocessing.max_points = 1;
  loaded.localizer.time_budget.max_update_time = 1.0;
  loaded.localizer.time_budget.min_points = 1;
  loaded.localizer.tracking_validation.max_correction_rotation = 0.0;
  loaded.localizer.tracking_validation.max_free_space_violation_ratio = 0.5;
  loaded.localizer.tracking_validation.max_free_space_crossing_ratio = 0.5;
  loaded.localizer.tracking_validation.free_space_beams = 1;
  loaded.localizer.covariance_inflation = 100.0;
  loaded.localizer.escalation.max_time_backwards = 99.0;
  loaded.localizer.escalation.max_odometry_speed = 99.0;
  loaded.localizer.escalation.max_odometry_angular_speed = 99.0;
  load(file, loaded);
  const Config d;
  CHECK(loaded.tracking.icp.max_correspondence_distance ==
        d.tracking.icp.max_correspondence_distance);
  CHECK(loaded.tracking.icp.max_iterations == d.tracking.icp.max_iterations);
  CHECK(loaded.tracking.icp.rotation_epsilon ==
        Approx(d.tracking.icp.rotation_epsilon).epsilon(1e-3));
  CHECK(loaded.preprocessing.max_points == d.preprocessing.max_points);
  CHECK(loaded.preprocessing.voxel_size == d.preprocessing.voxel_size);
  CHECK(loaded.localizer.time_budget.max_update_time == d.localizer.time_budget.max_update_time);
  CHECK(loaded.localizer.time_budget.min_points == d.localizer.time_budget.min_points);
  CHECK(loaded.recovery.objective == d.recovery.objective);
  CHECK(loaded.recovery.icp.max_correspondence_distance ==
        d.recovery.icp.max_correspondence_distance);
  CHECK(loaded.localizer.tracking_validation.max_correction_rotation ==
        Approx(d.localizer.tracking_validation.max_correction_rotation));
  const auto& tv = loaded.localizer.tracking_validation;
  CHECK(tv.max_free_space_violation_ratio ==
        d.localizer.tracking_validation.max_free_space_violation_ratio);
  CHECK(tv.max_free_space_crossing_ratio ==
        d.localizer.tracking_validation.max_free_space_crossing_ratio);
  CHECK(tv.free_space_beams == d.localizer.tracking_validation.free_space_beams);
  CHECK(loaded.localizer.recovery_validation.max_free_space_violation_ratio ==
        d.localizer.recovery_validation.max_free_space_violation_ratio);
  CHECK(loaded.localizer.recovery_validation.min_inlier_ratio ==
        d.localizer.recovery_validation.min_inlier_ratio);
  CHECK(loaded.localizer.escalation.lost_after_failures ==
        d.localizer.escalation.lost_after_failures);
  CHECK(loaded.localizer.covariance_inflation == d.localizer.covariance_inflation);
  const auto& le = loaded.localizer.escalation;
  CHECK(le.max_time_backwards == d.localizer.escalation.max_time_backwards);
  CHECK(le.max_odometry_speed == d.localizer.escalation.max_odometry_speed);
  CHECK(le.max_odometry_angular_speed == Approx(d.localizer.escalation.max_odometry_angular_speed));
  return loaded;
}

}  // namespace drl::test
