// Parameter files: the documented default files of both pipelines against the built-in
// defaults (through the sections they share), partial overrides, the planar global stage, and
// bad files as errors naming the file and the key.
#include <catch2/catch.hpp>
#include <cmath>
#include <drl/adapters/yaml_config.hpp>
#include <drl/adapters/yaml_spatial_config.hpp>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "config_checks.hpp"
#include "test_support.hpp"

namespace test_config {

using Catch::Contains;

namespace {
std::string writeYaml(const std::string& name, const std::string& text) {
  return drl::test::writeScratchFile("config", name, text);
}

/// Matches an error message that mentions every one of `words`.
class MentionsAll : public Catch::MatcherBase<std::string> {
 public:
  explicit MentionsAll(std::vector<std::string> words) : words_(std::move(words)) {}
  bool match(const std::string& what) const override {
    for (const auto& w : words_)
      if (what.find(w) == std::string::npos) return false;
    return true;
  }
  std::string describe() const override {
    std::string s = "mentions all of:";
    for (const auto& w : words_) s += " '" + w + "'";
    return s;
  }

 private:
  std::vector<std::string> words_;
};

/// A parameter file that must be rejected, and what the error must mention.
struct BadFile {
  std::string name, text;
  std::vector<std::string> mentions;
};

void checkRejected(const std::vector<BadFile>& files, drl::PlanarPipelineConfig& c) {
  for (const BadFile& b : files) {
    INFO(b.name);
    CHECK_THROWS_WITH(drl::loadPlanarConfig(writeYaml(b.name, b.text), c), MentionsAll(b.mentions));
  }
}
}  // namespace

TEST_CASE("the documented default parameter file matches the built-in defaults") {
  // Keys of the planar file only (the global stage, the map update) start off their defaults
  // too, so the file must list and read them.
  drl::PlanarPipelineConfig start;
  start.recovery.objective = drl::PlanarObjective::PointToLine;
  start.global.method = drl::PlanarGlobalMethod::None;
  start.global.branch_and_bound.max_hypotheses = 1;
  start.global.branch_and_bound.rotation_group_levels = 1;
  start.localizer.global_ranking.min_ratio_over_rival = 3.0;
  start.map_update.mode = drl::MapUpdateMode::Occupancy;
  start.map_update.occupancy.hit = 0.9;
  start.localizer.map_update.min_interval = 4.0;
  start.map_update.points.merge_limit = 7;
  const auto c = drl::test::checkSharedDefaults(
      DRL_SOURCE_DIR "/examples/config/planar_default.yaml", start,
      [](const std::string& f, auto& config) { drl::loadPlanarConfig(f, config); });
  CHECK(std::isinf(c.assembly.max_range));
  const drl::PlanarPipelineConfig d;
  CHECK(c.global.method == d.global.method);
  CHECK(c.global.branch_and_bound.max_hypotheses == d.global.branch_and_bound.max_hypotheses);
  CHECK(c.global.branch_and_bound.rotation_group_levels ==
        d.global.branch_and_bound.rotation_group_levels);
  CHECK(c.global.branch_and_bound.nms_rotation == Approx(d.global.branch_and_bound.nms_rotation));
  CHECK(c.localizer.global_ranking.min_ratio_over_rival ==
        d.localizer.global_ranking.min_ratio_over_rival);
  CHECK(c.localizer.global_refinement == d.localizer.global_refinement);
  CHECK(c.localizer.global_validation.min_inlier_ratio ==
        d.localizer.global_validation.min_inlier_ratio);
  CHECK(c.map_update.mode == d.map_update.mode);
  CHECK(c.map_update.occupancy.hit == d.map_update.occupancy.hit);
  CHECK(c.map_update.occupancy.clear_width == d.map_update.occupancy.clear_width);
  CHECK(c.map_update.points.voxel_size == d.map_update.points.voxel_size);
  CHECK(c.localizer.map_update.min_interval == d.localizer.map_update.min_interval);
  CHECK(c.map_update.points.merge_limit == d.map_update.points.merge_limit);
}

TEST_CASE("the documented 6 DoF parameter file matches the built-in defaults where shared") {
  drl::SpatialPipelineConfig start;
  start.recovery.objective = drl::SpatialObjective::PointToPoint;
  drl::test::checkSharedDefaults(
      DRL_SOURCE_DIR "/examples/config/spatial_default.yaml", start,
      [](const std::string& f, auto& c) { drl::loadSpatialConfig(f, c); });
}

TEST_CASE("the global stage's parameters override the defaults, and bad ones are errors") {
  drl::PlanarPipelineConfig c;
  const drl::PlanarPipelineConfig d;
  drl::loadPlanarConfig(writeYaml("global.yaml",
                                  "global:\n  method: features\n  refinement: recovery\n"
                                  "  branch_and_bound:\n    levels: 5\n"),
                        c);
  CHECK(c.global.method == drl::PlanarGlobalMethod::Features);
  CHECK(c.localizer.global_refinement == drl::Stage::Recovery);
  CHECK(c.global.branch_and_bound.levels == 5);
  checkRejected({{"gm.yaml", "global:\n  method: magic\n", {"global.method", "branch_and_bound"}},
                 {"gk.yaml",
                  "global:\n  branch_and_bound:\n    level: 3\n",
                  {"global.branch_and_bound.", "level"}},
                 {"gl.yaml", "global:\n  branch_and_bound:\n    levels: 40\n", {"levels"}},
                 {"gg.yaml",
                  "global:\n  branch_and_bound:\n    rotation_group_levels: -1\n",
                  {"rotation_group_levels"}},
                 {"gr.yaml", "global:\n  min_ratio_over_rival: 0.5\n", {"min_ratio_over_rival"}}},
                c);
  // A rejected file leaves the configuration as it was.
  CHECK(c.global.branch_and_bound.levels == 5);
  CHECK(c.localizer.global_ranking.min_ratio_over_rival ==
        d.localizer.global_ranking.min_ratio_over_rival);
}

TEST_CASE("the map update's parameters override the defaults, bad ones are errors naming the key") {
  drl::PlanarPipelineConfig c;
  drl::loadPlanarConfig(writeYaml("mu.yaml",
                                  "map_update:\n  mode: points-inliers\n  min_rotation_deg: 90\n"
                                  "  voxel_size: 0.1\n  miss: 0.4\n"),
                        c);
  CHECK(c.map_update.mode == drl::MapUpdateMode::PointsInliers);
  CHECK(c.localizer.map_update.min_rotation == Approx(M_PI / 2));
  CHECK(c.map_update.points.voxel_size == Approx(0.1f));
  CHECK(c.map_update.occupancy.miss == Approx(0.4));
  checkRejected({{"mm.yaml", "map_update:\n  mode: octomap\n", {"map_update.mode", "occupancy"}},
                 {"mk.yaml", "map_update:\n  hits: 0.7\n", {"map_update.", "hits"}},
                 {"mh.yaml", "map_update:\n  mode: occupancy\n  hit: 0.4\n", {"mh.yaml", "hit"}},
                 {"mc.yaml",
                  "map_update:\n  mode: occupancy\n  clamp_max: 0.5\n",
                  {"clamp_min < occupied_threshold < clamp_max"}},
                 {"mv.yaml", "map_update:\n  mode: points-full\n  voxel_size: 0\n", {"voxel_size"}},
                 {"mt.yaml", "map_update:\n  min_interval: -1\n", {"throttle"}}},
                c);
  CHECK(c.map_update.mode == drl::MapUpdateMode::PointsInliers);  // unchanged by the rejections

  // 6 DoF: point integration and occupancy voxels.
  drl::SpatialPipelineConfig sc;
  drl::loadSpatialConfig(
      writeYaml("smu.yaml", "map_update:\n  mode: points-outliers\n  voxel_size: 0.05\n"), sc);
  CHECK(sc.map_update.mode == drl::MapUpdateMode::PointsOutliers);
  CHECK(sc.map_update.points.voxel_size == Approx(0.05f));
  drl::loadSpatialConfig(writeYaml("smo.yaml",
                                   "map_update:\n  mode: occupancy\n  resolution: 0.1\n"
                                   "  hit: 0.7\n"),
                         sc);
  CHECK(sc.map_update.mode == drl::MapUpdateMode::Occupancy);
  CHECK(sc.map_update.occupancy.resolution == Approx(0.1));
  CHECK(sc.map_update.occupancy.hit == Approx(0.7));
  CHECK(sc.map_update.occupancy.ray_rules == drl::RayRules::Drl);
  drl::loadSpatialConfig(writeYaml("smq.yaml", "map_update:\n  ray_rules: octomap\n"), sc);
  CHECK(sc.map_update.occupancy.ray_rules == drl::RayRules::OctoMap);
  CHECK_THROWS_WITH(
      drl::loadSpatialConfig(writeYaml("smrr.yaml", "map_update:\n  ray_rules: octree\n"), sc),
      MentionsAll({"smrr.yaml", "ray_rules", "octree", "drl, octomap"}));
  CHECK_THROWS_WITH(
      drl::loadSpatialConfig(writeYaml("smr.yaml", "map_update:\n  resolution: 0\n"), sc),
      MentionsAll({"smr.yaml", "resolution"}));
  // 3 DoF occupancy lives in the grid's cells: no voxel size there, and its rays keep drl's
  // rules (ray_rules is a 6 DoF key).
  CHECK_THROWS_WITH(
      drl::loadPlanarConfig(writeYaml("pmr.yaml", "map_update:\n  resolution: 0.1\n"), c),
      MentionsAll({"map_update.", "resolution"}));
  CHECK_THROWS_WITH(
      drl::loadPlanarConfig(writeYaml("pmq.yaml", "map_update:\n  ray_rules: octomap\n"), c),
      MentionsAll({"map_update.", "ray_rules"}));
}

TEST_CASE("parameter files override only the keys present") {
  drl::PlanarPipelineConfig c;
  drl::loadPlanarConfig(
      writeYaml("partial.yaml", "tracking:\n  max_iterations: 7\n  kernel: tukey\n"), c);
  CHECK(c.tracking.icp.max_iterations == 7);
  CHECK(c.tracking.icp.kernel.type == drl::RobustKernelType::Tukey);
  CHECK(c.tracking.icp.max_correspondence_distance ==
        drl::PlanarPipelineConfig{}.tracking.icp.max_correspondence_distance);
  drl::PlanarPipelineConfig e;
  CHECK_NOTHROW(drl::loadPlanarConfig(writeYaml("empty.yaml", ""), e));
}

TEST_CASE("bad parameter files are errors naming the file and the key") {
  drl::PlanarPipelineConfig c;
  checkRejected({{"typo.yaml",
                  "tracking:\n  max_iteration: 7\n",
                  {"typo.yaml", "tracking.", "max_iteration", "max_iterations"}},
                 {"top.yaml", "trackin:\n  max_iterations: 7\n", {"unknown key 'trackin'"}},
                 {"type.yaml", "tracking:\n  max_iterations: many\n", {"max_iterations", "many"}},
                 {"enum.yaml", "tracking:\n  objective: ndt\n", {"objective", "point_to_line"}},
                 {"notmap.yaml", "tracking: 3\n", {"mapping"}},
                 {"syntax.yaml", "tracking: [1, 2\n", {"not valid YAML"}},
                 {"neg.yaml", "preprocessing:\n  max_points: -5\n", {"negative"}},
                 {"nan.yaml", "preprocessing:\n  voxel_size: .nan\n", {"NaN"}},
                 // Integers never wrap: 5e9 does not become 705032704 in a 32-bit field.
                 {"wrap.yaml",
                  "preprocessing:\n  max_points: 5000000000\n",
                  {"wrap.yaml", "max_points", "out of range", "4294967295"}},
                 {"ratio.yaml",
                  "tracking_validation:\n  min_inlier_ratio: 1.5\n",
                  {"tracking_validation", "min_inlier_ratio", "[0, 1]"}},
                 {"sectors.yaml",
                  "recovery_validation:\n  angular_sectors: 0\n",
                  {"recovery_validation", "angular_sectors"}},
                 {"inlier.yaml",
                  "global_validation:\n  inlier_distance: 0\n",
                  {"global_validation", "inlier_distance", "positive"}},
                 {"merge.yaml",
                  "map_update:\n  merge_limit: 70000\n",
                  {"merge.yaml", "merge_limit", "65535"}},
                 {"free.yaml",
                  "tracking_validation:\n  max_free_space_violation_ratio: -0.1\n",
                  {"max_free_space_violation_ratio"}},
                 {"twice.yaml",
                  "tracking:\n  max_iterations: 7\n  max_iterations: 9\n",
                  {"twice.yaml", "line 3", "max_iterations", "appears twice"}},
                 {"clearance.yaml",
                  "tracking_validation:\n  free_space_clearance: -1\n",
                  {"free_space_clearance"}}},
                c);
  CHECK_THROWS_WITH(drl::loadPlanarConfig("/nonexistent/params.yaml", c),
                    Contains("/nonexistent/params.yaml"));
  // The same range checks for a configuration built in code (the files call them).
  CHECK_NOTHROW(drl::ValidationConfig{}.validate());
  CHECK_NOTHROW(c.localizer.tracking_validation.validate());
  CHECK_THROWS_WITH(drl::ValidationConfig{.angular_sectors = 0}.validate(),
                    Contains("angular_sectors"));
  CHECK_THROWS_WITH(drl::ValidationConfig{.max_free_space_violation_ratio = 2.0}.validate(),
                    Contains("max_free_space_violation_ratio"));
}

}  // namespace test_config
