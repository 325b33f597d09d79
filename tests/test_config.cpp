#include <catch2/catch.hpp>
#include <drl/adapters/yaml_config.hpp>
#include <fstream>

#include "test_support.hpp"

using Catch::Contains;

namespace {
std::string writeYaml(const std::string& name, const std::string& text) {
  const auto p = drl::test::scratchDir("config") / name;
  std::ofstream(p) << text;
  return p.string();
}
}  // namespace

TEST_CASE("the documented default parameter file matches the built-in defaults") {
  drl::PlanarPipelineConfig loaded;
  // Start from deliberately different values so every key in the file must be read.
  loaded.tracking.icp.max_correspondence_distance = 9.0f;
  loaded.preprocessing.max_points = 1;
  loaded.localizer.tracking_validation.max_correction_rotation = 0.0;
  loaded.recovery.objective = drl::PlanarObjective::PointToLine;
  drl::loadPlanarConfig(DRL_SOURCE_DIR "/examples/config/planar_default.yaml", loaded);
  const drl::PlanarPipelineConfig d;
  CHECK(loaded.tracking.icp.max_correspondence_distance ==
        d.tracking.icp.max_correspondence_distance);
  CHECK(loaded.tracking.icp.max_iterations == d.tracking.icp.max_iterations);
  CHECK(loaded.tracking.icp.rotation_epsilon ==
        Approx(d.tracking.icp.rotation_epsilon).epsilon(1e-3));
  CHECK(loaded.preprocessing.max_points == d.preprocessing.max_points);
  CHECK(loaded.preprocessing.voxel_size == d.preprocessing.voxel_size);
  CHECK(loaded.recovery.objective == d.recovery.objective);
  CHECK(loaded.recovery.icp.max_correspondence_distance ==
        d.recovery.icp.max_correspondence_distance);
  CHECK(loaded.localizer.tracking_validation.max_correction_rotation ==
        Approx(d.localizer.tracking_validation.max_correction_rotation));
  CHECK(loaded.localizer.recovery_validation.min_inlier_ratio ==
        d.localizer.recovery_validation.min_inlier_ratio);
  CHECK(loaded.localizer.escalation.lost_after_failures ==
        d.localizer.escalation.lost_after_failures);
  CHECK(std::isinf(loaded.assembly.max_range));
}

TEST_CASE("the global stage's parameters load, and bad ones are errors") {
  drl::PlanarPipelineConfig c;
  c.global.method = drl::PlanarGlobalMethod::None;
  c.global.branch_and_bound.max_hypotheses = 1;
  c.localizer.global_ranking.min_ratio_over_rival = 3.0;
  drl::loadPlanarConfig(DRL_SOURCE_DIR "/examples/config/planar_default.yaml", c);
  const drl::PlanarPipelineConfig d;
  CHECK(c.global.method == d.global.method);
  CHECK(c.global.branch_and_bound.max_hypotheses == d.global.branch_and_bound.max_hypotheses);
  CHECK(c.global.branch_and_bound.nms_rotation == Approx(d.global.branch_and_bound.nms_rotation));
  CHECK(c.localizer.global_ranking.min_ratio_over_rival ==
        d.localizer.global_ranking.min_ratio_over_rival);
  CHECK(c.localizer.global_refinement == d.localizer.global_refinement);
  CHECK(c.localizer.global_validation.min_inlier_ratio ==
        d.localizer.global_validation.min_inlier_ratio);

  drl::loadPlanarConfig(writeYaml("global.yaml",
                                  "global:\n  method: features\n  refinement: recovery\n"
                                  "  branch_and_bound:\n    levels: 5\n"),
                        c);
  CHECK(c.global.method == drl::PlanarGlobalMethod::Features);
  CHECK(c.localizer.global_refinement == drl::Stage::Recovery);
  CHECK(c.global.branch_and_bound.levels == 5);
  CHECK_THROWS_WITH(drl::loadPlanarConfig(writeYaml("gm.yaml", "global:\n  method: magic\n"), c),
                    Contains("global.method") && Contains("branch_and_bound"));
  CHECK_THROWS_WITH(drl::loadPlanarConfig(
                        writeYaml("gk.yaml", "global:\n  branch_and_bound:\n    level: 3\n"), c),
                    Contains("global.branch_and_bound.") && Contains("level"));
  CHECK_THROWS_WITH(drl::loadPlanarConfig(
                        writeYaml("gl.yaml", "global:\n  branch_and_bound:\n    levels: 40\n"), c),
                    Contains("levels"));
  CHECK_THROWS_WITH(
      drl::loadPlanarConfig(writeYaml("gr.yaml", "global:\n  min_ratio_over_rival: 0.5\n"), c),
      Contains("min_ratio_over_rival"));
  // A rejected file leaves the configuration as it was.
  CHECK(c.global.branch_and_bound.levels == 5);
  CHECK(c.localizer.global_ranking.min_ratio_over_rival ==
        d.localizer.global_ranking.min_ratio_over_rival);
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
  CHECK_THROWS_WITH(
      drl::loadPlanarConfig(writeYaml("typo.yaml", "tracking:\n  max_iteration: 7\n"), c),
      Contains("typo.yaml") && Contains("tracking.") && Contains("max_iteration") &&
          Contains("max_iterations"));
  CHECK_THROWS_WITH(
      drl::loadPlanarConfig(writeYaml("top.yaml", "trackin:\n  max_iterations: 7\n"), c),
      Contains("unknown key 'trackin'"));
  CHECK_THROWS_WITH(
      drl::loadPlanarConfig(writeYaml("type.yaml", "tracking:\n  max_iterations: many\n"), c),
      Contains("max_iterations") && Contains("many"));
  CHECK_THROWS_WITH(
      drl::loadPlanarConfig(writeYaml("enum.yaml", "tracking:\n  objective: ndt\n"), c),
      Contains("objective") && Contains("point_to_line"));
  CHECK_THROWS_WITH(drl::loadPlanarConfig(writeYaml("notmap.yaml", "tracking: 3\n"), c),
                    Contains("mapping"));
  CHECK_THROWS_WITH(drl::loadPlanarConfig(writeYaml("syntax.yaml", "tracking: [1, 2\n"), c),
                    Contains("not valid YAML"));
  CHECK_THROWS_WITH(
      drl::loadPlanarConfig(writeYaml("neg.yaml", "preprocessing:\n  max_points: -5\n"), c),
      Contains("negative"));
  CHECK_THROWS_WITH(
      drl::loadPlanarConfig(writeYaml("nan.yaml", "preprocessing:\n  voxel_size: .nan\n"), c),
      Contains("NaN"));
  CHECK_THROWS_WITH(drl::loadPlanarConfig("/nonexistent/params.yaml", c),
                    Contains("/nonexistent/params.yaml"));
}
