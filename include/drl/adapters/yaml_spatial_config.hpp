#pragma once
// Loads a SpatialPipelineConfig (6 DoF) from a YAML parameter file: the sections only the 6 DoF
// pipeline has (preprocessing, map, re-acquisition); the shared ones (and map_update, without
// the occupancy keys) come from yaml_localizer_sections.hpp and the key rules from
// yaml_section.hpp (every key must be known, keys present override the defaults).
// examples/config/spatial_default.yaml lists every key with its default.

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "drl/adapters/yaml_localizer_sections.hpp"
#include "drl/adapters/yaml_section.hpp"
#include "drl/pipeline/spatial_pipeline_config.hpp"

namespace drl {

namespace detail {

/// A 3-vector written as [x, y, z] in the preprocessing section.
inline void readVector3(YamlSection& s, const std::string& key, Eigen::Vector3f& v) {
  std::vector<double> xyz{v.x(), v.y(), v.z()};
  s.field(key, xyz);
  s.require(xyz.size() == 3, key + " must be [x, y, z]");
  v = Eigen::Vector3f(static_cast<float>(xyz[0]), static_cast<float>(xyz[1]),
                      static_cast<float>(xyz[2]));
}

inline void readSpatialSections(YamlSection& top, SpatialPipelineConfig& config) {
  auto p = top.section("preprocessing");
  SpatialPreprocessConfig& pc = config.preprocessing;
  readRangeLimits(p, pc)
      .field("stride", pc.stride)
      .field("crop", pc.crop)
      .field("crop_negative", pc.crop_negative);
  readVector3(p, "crop_min", pc.crop_min);
  readVector3(p, "crop_max", pc.crop_max);
  readDownsampling(p, pc, config.localizer.time_budget);
  p.checkNoUnknownKeys();

  auto m = top.section("map");
  m.field("mls_radius", config.map.mls_radius)
      .field("mls_polynomial_order", config.map.mls_polynomial_order)
      .field("voxel_size", config.map.voxel_size)
      .field("normal_neighbours", config.map.normal_neighbours)
      .field("search_resolution", config.map.search_resolution)
      .field("cache", config.map.cache);
  m.checkNoUnknownKeys();

  const std::map<std::string, SpatialObjective> objectives{
      {"point_to_plane", SpatialObjective::PointToPlane},
      {"point_to_point", SpatialObjective::PointToPoint}};
  readTrackingAndRecovery(top, config, objectives, [](YamlSection& s, Icp3Config& icp) {
    s.field("min_information_ratio", icp.min_information_ratio);
  });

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
  readValidation(top.section("reacquisition_validation"), config.localizer.global_validation);

  readEscalation(top.section("escalation"), config.localizer.escalation);
  readCovariance(top.section("covariance"), config.localizer);
  readMapUpdate(top.section("map_update"), config.map_update, config.localizer.map_update,
                /*dimension=*/3);
}

/// Values no key rule catches; errors name the file.
inline void checkSpatialValues(const YamlSection& top, const SpatialPipelineConfig& config) {
  top.validated([&] { config.preprocessing.validate(); });
  top.validated([&] { config.localizer.time_budget.validate(); });
  top.validated([&] { config.reacquisition.validate(); });
  top.require(config.map.search_resolution > 0.0f, "map.search_resolution must be positive");
  top.require(config.map.voxel_size >= 0.0f, "map.voxel_size must be >= 0");
  top.require(std::isfinite(config.map.mls_radius) && config.map.mls_radius >= 0.0,
              "map.mls_radius must be >= 0 (0: no smoothing)");
  top.require(config.map.mls_polynomial_order >= 0 && config.map.mls_polynomial_order <= 5,
              "map.mls_polynomial_order must be in 0 .. 5");
}

}  // namespace detail

/// Overrides `config` with the keys present in `file`; throws drl::Error on a missing or
/// malformed file, on any unknown key and on invalid values, and then leaves `config`
/// unchanged.
inline void loadSpatialConfig(const std::string& file, SpatialPipelineConfig& config) {
  detail::loadYamlConfig(file, config, detail::readSpatialSections, detail::checkSpatialValues);
}

/// The same from a parsed document (e.g. built from a Python dict); `origin` names it in
/// messages.
inline void loadSpatialConfig(const YAML::Node& root, const std::string& origin,
                              SpatialPipelineConfig& config) {
  detail::loadYamlConfigNode(root, origin, config, detail::readSpatialSections,
                             detail::checkSpatialValues);
}

}  // namespace drl
