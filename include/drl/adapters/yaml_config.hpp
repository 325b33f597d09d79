#pragma once
// Loads a PlanarPipelineConfig (3 DoF) from a YAML parameter file: the sections only the
// planar pipeline has (scan assembly, preprocessing, map, the global stage); the shared ones
// come from yaml_localizer_sections.hpp and the key rules from yaml_section.hpp.
// examples/config/planar_default.yaml lists every key with its default.

#include <map>
#include <string>

#include "drl/adapters/yaml_localizer_sections.hpp"
#include "drl/adapters/yaml_section.hpp"
#include "drl/pipeline/planar_pipeline_config.hpp"

namespace drl {

namespace detail {

inline void readPlanarSections(YamlSection& top, PlanarPipelineConfig& config) {
  auto a = top.section("assembly");
  ScanAssemblyConfig& ac = config.assembly;
  a.field("deskew", ac.deskew).field("deskew_knot_interval", ac.deskew_knot_interval);
  readRangeLimits(a, ac)
      .field("range_min_margin", ac.range_min_margin)
      .field("range_max_margin", ac.range_max_margin);
  a.checkNoUnknownKeys();

  auto p = top.section("preprocessing");
  readDownsampling(readRangeLimits(p, config.preprocessing), config.preprocessing,
                   config.localizer.time_budget);
  p.checkNoUnknownKeys();

  auto m = top.section("map");
  m.field("normal_radius", config.map.normal_radius)
      .field("lookup_resolution", config.map.lookup_resolution)
      .field("max_occupied_fraction", config.map.max_occupied_fraction)
      .field("cache", config.map.cache);
  m.checkNoUnknownKeys();

  const std::map<std::string, PlanarObjective> objectives{
      {"point_to_line", PlanarObjective::PointToLine},
      {"point_to_point", PlanarObjective::PointToPoint}};
  readTrackingAndRecovery(top, config, objectives, [](YamlSection&, Icp2Config&) {});
  readEscalation(top.section("escalation"), config.localizer.escalation);
  readCovariance(top.section("covariance"), config.localizer);
  readValidation(top.section("global_validation"), config.localizer.global_validation);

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
      .degreesField("same_pose_rotation_deg", config.localizer.global_ranking.same_rotation)
      .field("min_ratio_over_mirrored", config.localizer.min_ratio_over_mirrored);
  auto b = g.section("branch_and_bound");
  BranchAndBoundConfig& bc = gc.branch_and_bound;
  b.field("resolution", bc.grid.resolution)
      .field("sigma", bc.grid.sigma)
      .field("levels", bc.levels)
      .field("rotation_group_levels", bc.rotation_group_levels)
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
  g.checkNoUnknownKeys();

  readMapUpdate(top.section("map_update"), config.map_update, config.localizer.map_update,
                /*dimension=*/2);
}

/// Values no key rule catches; errors name the file and the key path.
inline void checkPlanarValues(const YamlSection& top, const PlanarPipelineConfig& config) {
  top.require(config.preprocessing.voxel_size > 0.0f, "preprocessing.voxel_size must be positive");
  top.validated([&] { config.localizer.time_budget.validate(); });
  top.require(config.map.lookup_resolution > 0.0f, "map.lookup_resolution must be positive");
  top.require(config.map.max_occupied_fraction >= 0.0 && config.map.max_occupied_fraction <= 1.0,
              "map.max_occupied_fraction must be within [0, 1]");
  const BranchAndBoundConfig& bc = config.global.branch_and_bound;
  top.require(bc.grid.resolution > 0.0f, "global.branch_and_bound.resolution must be positive");
  top.require(bc.levels >= 1 && bc.levels <= 16,
              "global.branch_and_bound.levels must be within [1, 16]");
  top.require(bc.rotation_group_levels >= 0 && bc.rotation_group_levels <= 16,
              "global.branch_and_bound.rotation_group_levels must be within [0, 16]");
  top.require(bc.relative_score >= 0.0 && bc.relative_score <= 1.0,
              "global.branch_and_bound.relative_score must be within [0, 1]");
  top.require(config.localizer.global_ranking.min_ratio_over_rival >= 1.0,
              "global.min_ratio_over_rival must be >= 1");
  top.require(config.localizer.min_ratio_over_mirrored >= 0.0,
              "global.min_ratio_over_mirrored must be >= 0 (0: off)");
}

}  // namespace detail

/// Overrides `out` with the keys present in `file`; throws drl::Error on a missing or
/// malformed file, on any unknown key and on invalid values, and then leaves `out` unchanged.
inline void loadPlanarConfig(const std::string& file, PlanarPipelineConfig& out) {
  detail::loadYamlConfig(file, out, detail::readPlanarSections, detail::checkPlanarValues);
}

/// The same from a parsed document (e.g. built from a Python dict); `origin` names it in
/// messages.
inline void loadPlanarConfig(const YAML::Node& root, const std::string& origin,
                             PlanarPipelineConfig& out) {
  detail::loadYamlConfigNode(root, origin, out, detail::readPlanarSections,
                             detail::checkPlanarValues);
}

}  // namespace drl
