// The 6 DoF pipeline pieces without datasets: SpatialPreprocessor (stride, range, transform,
// crop, voxel centroids, sample), the 6 DoF parameter file (defaults, unknown keys, bad values),
// OrientationSearch and makeSpatialLocalizer on a synthetic room with exact ground truth.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <drl/adapters/yaml_spatial_config.hpp>
#include <drl/pipeline/spatial_localizer.hpp>
#include <fstream>
#include <limits>
#include <random>
#include <vector>

#include "config_checks.hpp"
#include "spatial_room.hpp"
#include "test_support.hpp"

namespace test_spatial_pipeline {

using Catch::Contains;

namespace {

std::string writeYaml(const std::string& name, const std::string& text) {
  return drl::test::writeScratchFile("spatial_config", name, text);
}

/// The closed room with 4 mm of jitter (spatial_room.hpp).
drl::PointCloud room() { return drl::test::closedRoomCloud(0.004f); }

/// What a sensor at `sensor` (base frame = sensor frame) sees of the map, in its own frame.
std::vector<Eigen::Vector3f> scanFrom(const drl::PointCloud& map, const drl::Pose3& sensor) {
  std::vector<Eigen::Vector3f> out;
  const drl::Pose3 inv = sensor.inverse();
  for (const auto& p : map.points) out.push_back((inv * p.cast<double>()).cast<float>());
  return out;
}

}  // namespace

TEST_CASE("spatial preprocessing: stride, range, transform, crop, voxels and sample") {
  std::vector<Eigen::Vector3f> in;
  for (int i = 0; i < 10000; ++i)
    in.emplace_back(0.001f * static_cast<float>(i % 100), 0.001f * static_cast<float>(i / 100),
                    2.0f);
  in.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.0f, 1.0f);
  in.emplace_back(0.0f, 0.0f, 50.0f);  // beyond max_range
  drl::SpatialPreprocessConfig c;
  c.stride = 1;
  c.voxel_size = 0.05f;
  c.max_range = 10.0f;
  drl::SpatialPreprocessor p(c);
  p.setSensorPose(drl::makePose3(1.0, 0.0, 0.0, 0.0, 0.0, 0.0));
  std::vector<Eigen::Vector3f> out;
  p.apply(in, out);
  CHECK(p.keptBeforeVoxels() == 10000u);  // NaN and the far point dropped
  // 0.1 x 0.1 m patch in 5 cm voxels (x shifted by the sensor pose): 4 centroids at most 9
  // (voxel boundaries need not align with the patch).
  CHECK(out.size() >= 4u);
  CHECK(out.size() <= 9u);
  for (const auto& q : out) {
    CHECK(q.allFinite());
    CHECK(q.x() >= 1.0f);
    CHECK(q.z() == Approx(2.0f));
  }
  SECTION("stride and max_points bound the output; the same input gives the same output") {
    c.stride = 7;
    c.voxel_size = 0.002f;
    c.max_points = 50;
    drl::SpatialPreprocessor a(c), b(c);
    std::vector<Eigen::Vector3f> oa, ob;
    a.apply(in, oa);
    b.apply(in, ob);
    CHECK(a.keptBeforeVoxels() <= in.size() / 7 + 1);
    CHECK(oa.size() == 50u);
    CHECK(oa == ob);
    // Grows its table once for many voxels, then keeps working.
    std::vector<Eigen::Vector3f> many;
    for (int i = 0; i < 100000; ++i)
      many.emplace_back(0.01f * static_cast<float>(i % 300), 0.01f * static_cast<float>(i / 300),
                        1.0f);
    a.apply(many, oa);
    CHECK(a.voxels() > 10000u);
    CHECK(oa.size() == 50u);
  }
  SECTION("crop box in the base frame") {
    c.crop = true;
    c.crop_min = Eigen::Vector3f(1.05f, -1.0f, -1.0f);
    c.crop_max = Eigen::Vector3f(2.0f, 1.0f, 3.0f);
    drl::SpatialPreprocessor q(c);
    q.setSensorPose(drl::makePose3(1.0, 0.0, 0.0, 0.0, 0.0, 0.0));
    q.apply(in, out);
    for (const auto& v : out) CHECK(v.x() >= 1.05f);
  }
  SECTION("bad configuration is an error") {
    c.voxel_size = 0.0f;
    CHECK_THROWS_AS(drl::SpatialPreprocessor(c), drl::Error);
    c.voxel_size = 0.05f;
    c.stride = 0;
    CHECK_THROWS_AS(drl::SpatialPreprocessor(c), drl::Error);
  }
  SECTION("empty input") {
    p.apply(std::vector<Eigen::Vector3f>{}, out);
    CHECK(out.empty());
  }
}

TEST_CASE("spatial preprocessing: voxels on both sides of the origin, keys beyond range dropped") {
  drl::SpatialPreprocessConfig c;
  c.stride = 1;
  c.voxel_size = 0.1f;
  drl::SpatialPreprocessor p(c);
  // Two points each in the voxels [-0.1, 0) and [0, 0.1) along x: a floor that rounded towards
  // zero would merge them into one centroid at x = 0.
  const std::vector<Eigen::Vector3f> in = {
      {-0.08f, 0.01f, 0.01f}, {-0.02f, 0.01f, 0.01f}, {0.02f, 0.01f, 0.01f}, {0.08f, 0.01f, 0.01f}};
  std::vector<Eigen::Vector3f> out;
  p.apply(in, out);
  REQUIRE(out.size() == 2u);
  std::vector<float> xs = {out[0].x(), out[1].x()};
  std::sort(xs.begin(), xs.end());
  CHECK(xs[0] == Approx(-0.05f));
  CHECK(xs[1] == Approx(0.05f));

  // 1 um voxels: a point 0.5 m away is 500 000 voxels out, inside the packed key's +-2^20;
  // one 2 m away (2 000 000 voxels) cannot be keyed and is dropped, not wrapped onto another.
  c.voxel_size = 1e-6f;
  drl::SpatialPreprocessor fine(c);
  fine.apply(
      std::vector<Eigen::Vector3f>{{0.5f, 0.0f, 0.0f}, {2.0f, 0.0f, 0.0f}, {0.0f, -2.0f, 0.0f}},
      out);
  CHECK(fine.keptBeforeVoxels() == 1u);
  REQUIRE(out.size() == 1u);
  CHECK(out[0].x() == Approx(0.5f));
}

TEST_CASE("the documented 6 DoF parameter file matches the built-in defaults") {
  drl::SpatialPipelineConfig loaded;
  loaded.tracking.icp.max_correspondence_distance = 9.0f;
  loaded.preprocessing.max_points = 1;
  loaded.preprocessing.stride = 11;
  loaded.recovery.objective = drl::SpatialObjective::PointToPoint;
  loaded.localizer.tracking_validation.max_correction_rotation = 0.0;
  loaded.reacquisition.yaw_steps = 3;
  loaded.map.search_resolution = 1.0f;
  // The keys both pipelines' files share, then the 6 DoF ones.
  loaded = drl::test::checkSharedDefaults(
      DRL_SOURCE_DIR "/examples/config/spatial_default.yaml", loaded,
      [](const std::string& f, drl::SpatialPipelineConfig& c) { drl::loadSpatialConfig(f, c); });
  const drl::SpatialPipelineConfig d;
  CHECK(loaded.tracking.icp.min_information_ratio == d.tracking.icp.min_information_ratio);
  CHECK(loaded.preprocessing.stride == d.preprocessing.stride);
  CHECK(loaded.preprocessing.crop_max == d.preprocessing.crop_max);
  CHECK(loaded.recovery.icp.kernel.scale == d.recovery.icp.kernel.scale);
  CHECK(loaded.reacquisition.yaw_steps == d.reacquisition.yaw_steps);
  CHECK(loaded.reacquisition.max_yaw == Approx(d.reacquisition.max_yaw));
  CHECK(loaded.map.search_resolution == d.map.search_resolution);
}

TEST_CASE("bad 6 DoF parameter files are errors naming the file and the key") {
  drl::SpatialPipelineConfig c;
  CHECK_THROWS_WITH(
      drl::loadSpatialConfig(writeYaml("typo.yaml", "preprocessing:\n  voxel: 0.1\n"), c),
      Contains("typo.yaml") && Contains("preprocessing.") && Contains("voxel_size"));
  CHECK_THROWS_WITH(
      drl::loadSpatialConfig(writeYaml("top.yaml", "trackng:\n  max_iterations: 7\n"), c),
      Contains("unknown key 'trackng'"));
  CHECK_THROWS_WITH(
      drl::loadSpatialConfig(writeYaml("enum.yaml", "tracking:\n  objective: point_to_line\n"), c),
      Contains("objective") && Contains("point_to_plane"));
  CHECK_THROWS_WITH(
      drl::loadSpatialConfig(writeYaml("vec.yaml", "preprocessing:\n  crop_min: [1, 2]\n"), c),
      Contains("crop_min"));
  CHECK_THROWS_WITH(
      drl::loadSpatialConfig(writeYaml("zero.yaml", "preprocessing:\n  stride: 0\n"), c),
      Contains("stride"));
  c = {};  // a failed load may have changed keys read before the error
  CHECK_THROWS_WITH(
      drl::loadSpatialConfig(writeYaml("reacq.yaml", "reacquisition:\n  yaw_steps: 0\n"), c),
      Contains("orientation search"));
  CHECK_THROWS_WITH(drl::loadSpatialConfig("/nonexistent/spatial.yaml", c),
                    Contains("/nonexistent/spatial.yaml"));
  drl::SpatialPipelineConfig e;
  CHECK_NOTHROW(
      drl::loadSpatialConfig(writeYaml("partial.yaml", "tracking:\n  max_iterations: 7\n"), e));
  CHECK(e.tracking.icp.max_iterations == 7);
}

TEST_CASE("the ready-made 6 DoF localizer tracks in a synthetic room and rejects bad input") {
  const drl::PointCloud map_cloud = room();
  auto cfg = drl::test::withoutWallTimeLimits(drl::SpatialPipelineConfig{});
  cfg.map.search_resolution = 0.04f;  // a coarser voxel hash builds 8x faster (sanitizer runs)
  cfg.preprocessing.stride = 1;
  using L = drl::SpatialLocalizer<>;
  L loc = drl::makeSpatialLocalizer<L>(map_cloud, cfg);
  const drl::Pose3 truth = drl::makePose3(1.5, 1.2, 1.3, 0.05, -0.1, 0.4);
  const auto scan = scanFrom(map_cloud, truth);
  loc.setPose(truth * drl::makePose3(0.03, -0.02, 0.02, 0.01, 0.01, -0.02), 0.0);
  const drl::UpdateReport r = loc.update(scan, drl::Pose3::Identity(), 0.1);
  INFO(drl::toString(r.status) << " " << drl::rejectReasonsToString(r.validation.reasons));
  CHECK(r.status == drl::Status::Tracking);
  CHECK((r.pose.translation() - truth.translation()).norm() < 0.003);
  CHECK(drl::rotationAngle(r.pose.linear().transpose() * truth.linear()) < drl::radians(0.1));
  CHECK(r.points_filtered <= cfg.preprocessing.max_points);
  // An empty and an all-NaN cloud are rejected without a NaN pose.
  const drl::UpdateReport e =
      loc.update(std::vector<Eigen::Vector3f>{}, drl::Pose3::Identity(), 0.2);
  CHECK_FALSE(e.accepted());
  CHECK(drl::isFinite(e.pose));
  const std::vector<Eigen::Vector3f> nan(
      1000, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  const drl::UpdateReport n = loc.update(nan, drl::Pose3::Identity(), 0.3);
  CHECK_FALSE(n.accepted());
  CHECK(drl::isFinite(n.pose));
  // A map without normals gets PCA normals; an empty map is an error.
  drl::PointCloud bare = map_cloud;
  bare.normals.clear();
  CHECK(drl::makeSpatialMap<drl::VoxelHash3>(bare, cfg).hasNormals());
  CHECK_THROWS_AS(drl::makeSpatialMap<drl::VoxelHash3>(drl::PointCloud{}, cfg), drl::Error);
}

TEST_CASE("orientation search re-acquires a camera turned 40 degrees from its last pose") {
  const drl::PointCloud map_cloud = room();
  auto cfg = drl::test::withoutWallTimeLimits(drl::SpatialPipelineConfig{});
  cfg.map.search_resolution = 0.04f;  // a coarser voxel hash builds 8x faster (sanitizer runs)
  const auto map = drl::makeSpatialMap<drl::VoxelHash3>(map_cloud, cfg);
  const drl::Pose3 truth = drl::makePose3(1.0, 1.5, 1.2, 0.0, 0.3, 0.2);
  std::vector<Eigen::Vector3f> scan;
  for (const auto& p : scanFrom(map_cloud, truth))
    if (p.x() > 0.5f && std::abs(p.y()) < p.x() && std::abs(p.z()) < p.x())
      scan.push_back(p);  // a 90 deg wedge
  drl::OrientationSearch search(cfg.reacquisition);
  const drl::Pose3 last = truth * drl::makePose3(0, 0, 0, 0, 0, drl::radians(40.0));
  const auto hyp = search.estimate(map, scan, last);
  REQUIRE_FALSE(hyp.empty());
  double best = 1e9;
  for (const auto& h : hyp)
    best = std::min(best, drl::rotationAngle(h.pose.linear().transpose() * truth.linear()));
  CHECK(best < drl::radians(5.0));
  CHECK(search.estimate(map, scan, std::nullopt).empty());
}

}  // namespace test_spatial_pipeline
