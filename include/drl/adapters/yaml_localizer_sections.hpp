#pragma once
// Readers for the parameter-file sections both pipelines (3 and 6 DoF) share: the ICP fields
// every stage has, each stage's validation, DRL's escalation rules (paper section 2.5), the map
// update (section 2.6) and the range and down-sampling keys of their preprocessing.
// The planar (yaml_config.hpp) and spatial (yaml_spatial_config.hpp) loaders add their own.

#include <map>
#include <string>

#include "drl/adapters/yaml_section.hpp"
#include "drl/pipeline/localizer_config.hpp"
#include "drl/registration/robust_kernel.hpp"
#include "drl/validation/validation_config.hpp"

namespace drl::detail {

/// The range limits of a preprocessing (or of the scan assembly): min_range, max_range.
template <class Config>
YamlSection& readRangeLimits(YamlSection& s, Config& c) {
  return s.field("min_range", c.min_range).field("max_range", c.max_range);
}

/// The down-sampling both pipelines' preprocessing ends with: voxel_size, max_points, seed,
/// and the time budget that adapts the sample size (max_update_time, min_points).
template <class Config>
YamlSection& readDownsampling(YamlSection& s, Config& c, UpdateTimeBudgetConfig& budget) {
  return s.field("voxel_size", c.voxel_size)
      .field("max_points", c.max_points)
      .field("seed", c.seed)
      .field("max_update_time", budget.max_update_time)
      .field("min_points", budget.min_points);
}

/// The fields every ICP configuration has (Icp2Config, Icp3Config).
template <class IcpConfig>
YamlSection& readIcpCommon(YamlSection& s, IcpConfig& i) {
  return s.field("max_correspondence_distance", i.max_correspondence_distance)
      .field("max_iterations", i.max_iterations)
      .field("translation_epsilon", i.translation_epsilon)
      .degreesField("rotation_epsilon_deg", i.rotation_epsilon)
      .field("relative_error_epsilon", i.relative_error_epsilon)
      .field("max_time", i.max_time)
      .field("min_correspondences", i.min_correspondences)
      .enumField("kernel", i.kernel.type,
                 std::map<std::string, RobustKernelType>{{"none", RobustKernelType::None},
                                                         {"huber", RobustKernelType::Huber},
                                                         {"cauchy", RobustKernelType::Cauchy},
                                                         {"tukey", RobustKernelType::Tukey}})
      .field("kernel_scale", i.kernel.scale);
}

inline void readValidation(YamlSection s, ValidationConfig& v) {
  s.field("inlier_distance", v.inlier_distance)
      .field("min_points", v.min_points)
      .field("min_inlier_ratio", v.min_inlier_ratio)
      .field("max_inlier_rmse", v.max_inlier_rmse)
      .field("angular_sectors", v.angular_sectors)
      .field("min_inlier_angular_coverage", v.min_inlier_angular_coverage)
      .field("max_outlier_angular_dominance", v.max_outlier_angular_dominance)
      .field("max_correction_translation", v.max_correction_translation)
      .degreesField("max_correction_rotation_deg", v.max_correction_rotation)
      .field("max_translation_from_last", v.max_translation_from_last)
      .degreesField("max_rotation_from_last_deg", v.max_rotation_from_last)
      .field("max_free_space_violation_ratio", v.max_free_space_violation_ratio)
      .field("max_free_space_crossing_ratio", v.max_free_space_crossing_ratio)
      .field("free_space_beams", v.free_space_beams)
      .field("free_space_clearance", v.free_space_clearance)
      .field("free_space_end_margin", v.free_space_end_margin);
  s.checkNoUnknownKeys();
  s.validatedHere([&] { v.validate(); });
}

/// One stage section: its objective (one of `objectives`), the common ICP fields, then
/// more(section, icp) for the fields only this pipeline's ICP has.
template <class StageConfig, class Objective, class More>
void readStage(YamlSection s, StageConfig& c, const std::map<std::string, Objective>& objectives,
               More&& more) {
  s.enumField("objective", c.objective, objectives);
  more(readIcpCommon(s, c.icp), c.icp);
  s.checkNoUnknownKeys();
}

/// The tracking and recovery stages (see readStage) and their validations, in this order in
/// both pipelines' files.
template <class PipelineConfig, class Objective, class More>
void readTrackingAndRecovery(YamlSection& top, PipelineConfig& config,
                             const std::map<std::string, Objective>& objectives, More&& more) {
  readStage(top.section("tracking"), config.tracking, objectives, more);
  readStage(top.section("recovery"), config.recovery, objectives, more);
  readValidation(top.section("tracking_validation"), config.localizer.tracking_validation);
  readValidation(top.section("recovery_validation"), config.localizer.recovery_validation);
}

/// DRL's escalation rules.
inline void readEscalation(YamlSection s, EscalationConfig& ec) {
  s.field("recovery_min_failures", ec.recovery_min_failures)
      .field("recovery_min_time_without_pose", ec.recovery_min_time_without_pose)
      .field("lost_after_failures", ec.lost_after_failures)
      .field("lost_after_time", ec.lost_after_time)
      .field("max_odometry_translation", ec.max_odometry_translation)
      .degreesField("max_odometry_rotation_deg", ec.max_odometry_rotation)
      .field("max_odometry_speed", ec.max_odometry_speed)
      .degreesField("max_odometry_angular_speed_deg", ec.max_odometry_angular_speed)
      .field("max_time_backwards", ec.max_time_backwards);
  s.checkNoUnknownKeys();
  s.require(ec.recovery_min_time_without_pose >= 0.0 && ec.lost_after_time >= 0.0 &&
                ec.max_time_backwards >= 0.0,
            "escalation: recovery_min_time_without_pose, lost_after_time and max_time_backwards "
            "must not be negative");
  s.require(ec.max_odometry_translation > 0.0 && ec.max_odometry_rotation > 0.0 &&
                ec.max_odometry_speed > 0.0 && ec.max_odometry_angular_speed > 0.0,
            "escalation: max_odometry_translation, max_odometry_rotation_deg, max_odometry_speed "
            "and max_odometry_angular_speed_deg must be positive");
}

/// How the reported covariance is scaled (LocalizerConfig::covariance_inflation).
inline void readCovariance(YamlSection s, LocalizerConfig& lc) {
  s.field("inflation", lc.covariance_inflation);
  s.checkNoUnknownKeys();
  s.require(lc.covariance_inflation > 0.0, "covariance.inflation must be positive");
}

/// The map update (paper section 2.6) of a `dimension` (2 or 3) pipeline: mode, point
/// integration and the occupancy sensor model (MapUpdateConfig; the voxel size in 3D only);
/// how often (MapUpdateThrottle). Values are checked by MapUpdateConfig::validate, named by key.
inline void readMapUpdate(YamlSection s, MapUpdateConfig& mc, MapUpdateThrottle& throttle,
                          int dimension) {
  std::map<std::string, MapUpdateMode> modes;
  for (const auto& entry : kMapUpdateModeNames) modes.emplace(entry.name, entry.value);
  s.enumField("mode", mc.mode, modes)
      .field("min_interval", throttle.min_interval)
      .field("min_translation", throttle.min_translation)
      .degreesField("min_rotation_deg", throttle.min_rotation)
      .field("voxel_size", mc.points.voxel_size)
      .field("inlier_distance", mc.points.inlier_distance)
      .field("normal_radius", mc.points.normal_radius)
      .field("merge_limit", mc.points.merge_limit);
  OccupancyModel& o = mc.occupancy;
  s.field("hit", o.hit)
      .field("miss", o.miss)
      .field("clamp_min", o.clamp_min)
      .field("clamp_max", o.clamp_max)
      .field("occupied_threshold", o.occupied_threshold)
      .field("map_occupied", o.map_occupied)
      .field("map_free", o.map_free)
      .field("max_range", o.max_range)
      .field("clear_margin", o.clear_margin)
      .field("clear_width", o.clear_width);
  // 3 DoF occupancy lives in the map's own grid cells; 6 DoF in voxels of this size.
  if (dimension == 3) {
    std::map<std::string, RayRules> rules;
    for (const auto& entry : kRayRulesNames) rules.emplace(entry.name, entry.value);
    s.field("resolution", o.resolution).enumField("ray_rules", o.ray_rules, rules);
  }
  if (dimension == 2)
    s.field("grow", o.grow)
        .field("slam_resolution", mc.slam_resolution)
        .field("no_return_range", o.no_return_range);
  s.checkNoUnknownKeys();
  s.validated([&] {
    throttle.validate();
    mc.validate();
  });
}

}  // namespace drl::detail
