#pragma once
// Loads a SpatialPipelineConfig (6 DoF) from a YAML parameter file, with the same rules as the
// planar loader (drl/adapters/yaml_config.hpp): every key must be known, an unknown or misspelt
// key is an error naming the file, the key path and the valid keys; keys present override the
// defaults. examples/config/spatial_default.yaml lists every key with its default.

#include <map>
#include <string>
#include <vector>

#include "drl/adapters/yaml_config.hpp"
#include "drl/pipeline/spatial_pipeline_config.hpp"

namespace drl {

namespace detail {

inline void readIcp3(YamlSection s, SpatialStageConfig& c) {
  s.enumField(
      "objective", c.objective,
      std::map<std::string, SpatialObjective>{{"point_to_plane", SpatialObjective::PointToPlane},
                                              {"point_to_point", SpatialObjective::PointToPoint}});
  readIcpCommon(s, c.icp).field("min_information_ratio", c.icp.min_information_ratio);
  s.checkNoUnknownKeys();
}

/// A 3-vector written as [x, y, z].
inline void readVector3(YamlSection& s, const std::string& key, Eigen::Vector3f& v,
                        const std::string& file) {
  std::vector<double> xyz{v.x(), v.y(), v.z()};
  s.field(key, xyz);
  if (xyz.size() != 3) {
    throw Error("parameter file '" + file + "': preprocessing." + key + " must be [x, y, z]");
  }
  v = Eigen::Vector3f(static_cast<float>(xyz[0]), static_cast<float>(xyz[1]),
                      static_cast<float>(xyz[2]));
}

}  // namespace detail

/// Overrides `config` with the keys present in `file`; throws drl::Error on a missing or
/// malformed file, on any unknown key and on invalid values.
inline void loadSpatialConfig(const std::string& file, SpatialPipelineConfig& config) {
  const YAML::Node root = detail::loadYamlFile(file);
  if (root.IsNull()) return;  // empty file: all defaults
  detail::YamlSection top(root, "", file);

  auto p = top.section("preprocessing");
  SpatialPreprocessConfig& pc = config.preprocessing;
  p.field("min_range", pc.min_range)
      .field("max_range", pc.max_range)
      .field("stride", pc.stride)
      .field("crop", pc.crop)
      .field("crop_negative", pc.crop_negative);
  detail::readVector3(p, "crop_min", pc.crop_min, file);
  detail::readVector3(p, "crop_max", pc.crop_max, file);
  p.field("voxel_size", pc.voxel_size).field("max_points", pc.max_points).field("seed", pc.seed);
  p.checkNoUnknownKeys();

  auto m = top.section("map");
  m.field("voxel_size", config.map.voxel_size)
      .field("normal_neighbours", config.map.normal_neighbours)
      .field("search_resolution", config.map.search_resolution);
  m.checkNoUnknownKeys();

  detail::readIcp3(top.section("tracking"), config.tracking);
  detail::readIcp3(top.section("recovery"), config.recovery);
  detail::readValidation(top.section("tracking_validation"), config.localizer.tracking_validation);
  detail::readValidation(top.section("recovery_validation"), config.localizer.recovery_validation);

  auto r = top.section("reacquisition");
  OrientationSearchConfig& rc = config.reacquisition;
  r.degreesField("max_yaw_deg", rc.max_yaw)
      .field("yaw_steps", rc.yaw_steps)
      .degreesField("max_pitch_deg", rc.max_pitch)
      .field("pitch_steps", rc.pitch_steps)
      .field("sample_points", rc.sample_points)
      .field("score_distance", rc.score_distance)
      .field("min_score", rc.min_score)
      .field("max_hypotheses", rc.max_hypotheses)
      .degreesField("min_separation_deg", rc.min_separation);
  r.checkNoUnknownKeys();
  detail::readValidation(top.section("reacquisition_validation"),
                         config.localizer.global_validation);

  detail::readEscalation(top.section("escalation"), config.localizer.escalation);
  top.checkNoUnknownKeys();

  try {
    pc.validate();
  } catch (const Error& err) {
    throw Error("parameter file '" + file + "': " + err.what());
  }
  try {
    config.reacquisition.validate();
  } catch (const Error& err) {
    throw Error("parameter file '" + file + "': " + err.what());
  }
  if (!(config.map.search_resolution > 0.0f))
    throw Error("parameter file '" + file + "': map.search_resolution must be positive");
  if (!(config.map.voxel_size >= 0.0f))
    throw Error("parameter file '" + file + "': map.voxel_size must be >= 0");
}

}  // namespace drl
