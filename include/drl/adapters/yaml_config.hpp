#pragma once
// Loads a PlanarPipelineConfig from a YAML parameter file (yaml-cpp). Every key must be known:
// an unknown or misspelt key is an error naming the file, the key path and the valid keys, so
// a typo never silently leaves a default in place. Only keys present override the defaults.

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "drl/pipeline/planar_pipeline_config.hpp"
#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"

namespace drl {

namespace detail {

class YamlSection {
 public:
  YamlSection(const YAML::Node& node, std::string path, std::string file)
      : node_(node),
        present_(node.IsDefined() && !node.IsNull()),
        path_(std::move(path)),
        file_(std::move(file)) {
    if (present_ && !node_.IsMap()) fail("must be a mapping of key: value");
  }

  template <class T>
  YamlSection& field(const std::string& key, T& value) {
    known_.push_back(key);
    if (!present_) return *this;
    const YAML::Node v = std::as_const(node_)[key];
    if (!v.IsDefined() || v.IsNull()) return *this;
    try {
      if constexpr (std::is_same_v<T, bool>) {
        value = v.as<bool>();
      } else if constexpr (std::is_floating_point_v<T>) {
        const double d = v.as<double>();
        if (std::isnan(d)) fail(key + ": must be a number, not NaN");  // .inf is allowed (no limit)
        value = static_cast<T>(d);
      } else if constexpr (std::is_integral_v<T>) {
        const long long i = v.as<long long>();
        if (i < 0 && std::is_unsigned_v<T>) fail(key + ": must not be negative");
        value = static_cast<T>(i);
      } else {
        value = v.as<T>();
      }
    } catch (const YAML::Exception&) {
      fail(key + ": cannot read value '" +
           (v.IsScalar() ? v.Scalar() : std::string("<non-scalar>")) + "'");
    }
    return *this;
  }

  /// An angle given in degrees in the file, stored in radians.
  YamlSection& degreesField(const std::string& key, double& radians_value) {
    double d = degrees(radians_value);
    field(key, d);
    radians_value = radians(d);
    return *this;
  }

  template <class E>
  YamlSection& enumField(const std::string& key, E& value, const std::map<std::string, E>& names) {
    std::string s;
    for (const auto& [n, e] : names)
      if (e == value) s = n;
    field(key, s);
    auto it = names.find(s);
    if (it == names.end()) {
      std::string valid;
      for (const auto& [n, e] : names) valid += (valid.empty() ? "" : ", ") + n;
      fail(key + ": unknown value '" + s + "' (valid: " + valid + ")");
    }
    value = it->second;
    return *this;
  }

  YamlSection section(const std::string& key) {
    known_.push_back(key);
    const YAML::Node child =
        present_ ? std::as_const(node_)[key] : YAML::Node(YAML::NodeType::Undefined);
    return YamlSection(child, path_.empty() ? key : path_ + "." + key, file_);
  }

  /// Call after declaring every field: rejects keys that were not declared.
  void checkNoUnknownKeys() const {
    if (!present_) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (std::find(known_.begin(), known_.end(), key) == known_.end()) {
        std::string valid;
        for (const auto& k : known_) valid += (valid.empty() ? "" : ", ") + k;
        fail("unknown key '" + key + "' (valid keys here: " + valid + ")");
      }
    }
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw Error("parameter file '" + file_ + "': " + (path_.empty() ? "" : path_ + ".") + what);
  }
  YAML::Node node_;
  bool present_ = false;
  std::string path_, file_;
  std::vector<std::string> known_;
};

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

inline void readIcp(YamlSection s, PlanarStageConfig& c) {
  s.enumField(
      "objective", c.objective,
      std::map<std::string, PlanarObjective>{{"point_to_line", PlanarObjective::PointToLine},
                                             {"point_to_point", PlanarObjective::PointToPoint}});
  readIcpCommon(s, c.icp);
  s.checkNoUnknownKeys();
}

/// DRL's escalation rules (both pipelines).
inline void readEscalation(YamlSection s, EscalationConfig& ec) {
  s.field("recovery_min_failures", ec.recovery_min_failures)
      .field("recovery_min_time_without_pose", ec.recovery_min_time_without_pose)
      .field("lost_after_failures", ec.lost_after_failures)
      .field("lost_after_time", ec.lost_after_time)
      .field("max_odometry_translation", ec.max_odometry_translation)
      .degreesField("max_odometry_rotation_deg", ec.max_odometry_rotation);
  s.checkNoUnknownKeys();
}

/// The parsed file; a missing or malformed file is a drl::Error naming it.
inline YAML::Node loadYamlFile(const std::string& file) {
  try {
    return YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw Error("cannot open parameter file '" + file + "'");
  } catch (const YAML::Exception& e) {
    throw Error("parameter file '" + file + "' is not valid YAML: " + e.what());
  }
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
      .degreesField("max_rotation_from_last_deg", v.max_rotation_from_last);
  s.checkNoUnknownKeys();
}

}  // namespace detail

/// Overrides `out` with the keys present in `file`; throws drl::Error on a missing or
/// malformed file, on any unknown key and on invalid values, and then leaves `out` unchanged.
inline void loadPlanarConfig(const std::string& file, PlanarPipelineConfig& out) {
  PlanarPipelineConfig config = out;  // all or nothing: `out` changes only on success
  const YAML::Node root = detail::loadYamlFile(file);
  if (root.IsNull()) return;  // empty file: nothing overridden
  detail::YamlSection top(root, "", file);

  auto a = top.section("assembly");
  a.field("deskew", config.assembly.deskew)
      .field("deskew_knot_interval", config.assembly.deskew_knot_interval)
      .field("min_range", config.assembly.min_range)
      .field("max_range", config.assembly.max_range)
      .field("range_min_margin", config.assembly.range_min_margin)
      .field("range_max_margin", config.assembly.range_max_margin);
  a.checkNoUnknownKeys();

  auto p = top.section("preprocessing");
  p.field("min_range", config.preprocessing.min_range)
      .field("max_range", config.preprocessing.max_range)
      .field("voxel_size", config.preprocessing.voxel_size)
      .field("max_points", config.preprocessing.max_points)
      .field("seed", config.preprocessing.seed);
  p.checkNoUnknownKeys();

  auto m = top.section("map");
  m.field("normal_radius", config.map.normal_radius)
      .field("lookup_resolution", config.map.lookup_resolution);
  m.checkNoUnknownKeys();

  detail::readIcp(top.section("tracking"), config.tracking);
  detail::readIcp(top.section("recovery"), config.recovery);
  detail::readValidation(top.section("tracking_validation"), config.localizer.tracking_validation);
  detail::readValidation(top.section("recovery_validation"), config.localizer.recovery_validation);

  detail::readEscalation(top.section("escalation"), config.localizer.escalation);

  detail::readValidation(top.section("global_validation"), config.localizer.global_validation);
  auto g = top.section("global");
  PlanarGlobalConfig& gc = config.global;
  g.enumField("method", gc.method,
              std::map<std::string, PlanarGlobalMethod>{
                  {"none", PlanarGlobalMethod::None},
                  {"branch_and_bound", PlanarGlobalMethod::BranchAndBound},
                  {"features", PlanarGlobalMethod::Features}})
      .field("feature_cache", gc.feature_cache)
      .enumField("refinement", config.localizer.global_refinement,
                 std::map<std::string, Stage>{{"tracking", Stage::Tracking},
                                              {"recovery", Stage::Recovery}})
      .field("min_ratio_over_rival", config.localizer.global_ranking.min_ratio_over_rival)
      .field("same_pose_translation", config.localizer.global_ranking.same_translation)
      .degreesField("same_pose_rotation_deg", config.localizer.global_ranking.same_rotation);
  {
    auto b = g.section("branch_and_bound");
    BranchAndBoundConfig& bc = gc.branch_and_bound;
    b.field("resolution", bc.grid.resolution)
        .field("sigma", bc.grid.sigma)
        .field("levels", bc.levels)
        .degreesField("angular_step_deg", bc.angular_step)
        .field("max_points", bc.max_points)
        .field("max_range", bc.max_range)
        .field("min_points", bc.min_points)
        .field("min_score", bc.min_score)
        .field("relative_score", bc.relative_score)
        .field("max_hypotheses", bc.max_hypotheses)
        .field("nms_translation", bc.nms_translation)
        .degreesField("nms_rotation_deg", bc.nms_rotation);
    b.checkNoUnknownKeys();
  }
  g.checkNoUnknownKeys();
  top.checkNoUnknownKeys();

  if (!(config.preprocessing.voxel_size > 0.0f))
    throw Error("parameter file '" + file + "': preprocessing.voxel_size must be positive");
  if (!(config.map.lookup_resolution > 0.0f))
    throw Error("parameter file '" + file + "': map.lookup_resolution must be positive");
  const BranchAndBoundConfig& bc = config.global.branch_and_bound;
  if (!(bc.grid.resolution > 0.0f))
    throw Error("parameter file '" + file +
                "': global.branch_and_bound.resolution must be positive");
  if (bc.levels < 1 || bc.levels > 16)
    throw Error("parameter file '" + file +
                "': global.branch_and_bound.levels must be within [1, 16]");
  if (!(bc.relative_score >= 0.0 && bc.relative_score <= 1.0))
    throw Error("parameter file '" + file +
                "': global.branch_and_bound.relative_score must be within [0, 1]");
  if (!(config.localizer.global_ranking.min_ratio_over_rival >= 1.0))
    throw Error("parameter file '" + file + "': global.min_ratio_over_rival must be >= 1");
  out = std::move(config);
}

}  // namespace drl
