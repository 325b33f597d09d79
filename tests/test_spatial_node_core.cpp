// drl::SpatialNodeCore, the ROS-free logic of drl_node with a point-cloud map: a simulated
// depth camera's clouds and transforms as messages give exactly the poses of drl_localize_3d's
// offline replay; clouds wait for their transforms and are dropped, counted, when none come;
// non-finite points are left out; the updated map is handed out at most every
// map_publish_period, and only with a map update.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <drl/compiled/configured_spatial_localizers.hpp>
#include <drl/node/spatial_node_core.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/sim/camera_trajectory.hpp>
#include <drl/sim/depth_dataset_simulator.hpp>
#include <drl/sim/surfel_map.hpp>
#include <drl/sim/synthetic_scene.hpp>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace test_spatial_node_core {

namespace {

constexpr const char* kTopic = "/camera/depth/points";

struct Scene {
  drl::PointCloud map = drl::sim::makeSyntheticScene(0.02f);
  drl::Dataset data;
  drl::Pose3 start = drl::Pose3::Identity();
};

/// A Kinect-like camera with odometry flying over the built-in scene: small frames (this tests
/// the node's logic, not the accuracy), written to disk as drl_simulate_depth writes them.
const Scene& scene() {
  static const Scene s = [] {
    Scene sc;
    const auto surfels = drl::sim::SurfelMap::fromCloud(sc.map);
    const drl::sim::CameraTrajectory path(drl::sim::CameraTrajectoryOptions{},
                                          surfels.min.cast<double>(), surfels.max.cast<double>());
    drl::sim::DepthSimulationConfig c;
    c.frames = 15;
    c.camera.width = 160;
    c.camera.height = 120;
    c.odometry = true;
    const std::string dir = drl::test::scratchDir("spatial_node_core").string();
    sc.data = drl::sim::simulateDepthDataset(
        surfels, [&](double t) { return path.pose(t); }, c, dir);
    sc.start = path.pose(0.0);
    return sc;
  }();
  return s;
}

/// The documented parameters with a 4 cm nearest-point hash: 8 times fewer voxels to
/// precompute under the sanitizers; no wall-time limits.
drl::SpatialPipelineConfig fastConfig() {
  drl::SpatialPipelineConfig c = drl::test::withoutWallTimeLimits(drl::SpatialPipelineConfig{});
  c.map.search_resolution = 0.04f;
  return c;
}

drl::NodeConfig cameraNode() {
  drl::NodeConfig n;
  n.base_frame_id = "camera_link";
  return n;
}

struct Accepted {
  double stamp;
  drl::Pose3 pose;
};

/// drl_localize_3d's replay (examples/localize_3d_run.hpp): the initial pose at the first
/// cloud, the sensor pose and odometry looked up at each cloud's stamp.
std::vector<Accepted> offline(const Scene& s, const drl::SpatialPipelineConfig& c) {
  const auto& frames = s.data.clouds.at(kTopic);
  drl::TransformBuffer tf;
  s.data.fillTransformBuffer(tf);
  auto localizer = drl::makeConfiguredSpatialLocalizer(s.map, c);
  localizer.setPose(s.start, frames.front().stamp);
  std::vector<Accepted> out;
  drl::StampedCloud cloud;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    s.data.loadCloud(kTopic, k, cloud);
    localizer.preprocess.setSensorPose(tf.lookup("camera_link", cloud.frame_id, cloud.stamp));
    const drl::UpdateReport r =
        localizer.update(cloud.cloud, tf.lookup("odom", "camera_link", cloud.stamp), cloud.stamp);
    if (r.accepted()) out.push_back({r.stamp, r.pose});
  }
  return out;
}

struct Online {
  std::vector<Accepted> accepted;
  std::size_t updates = 0, maps = 0;
  bool map_to_odom_consistent = true;
  bool published_map_is_current = true;  // the handed-out cloud is the localizer's map
  std::vector<double> map_stamps;
  drl::NodeCounters counters;
};

/// The same data as messages in time order. Each cloud arrives before the odometry sample of
/// its own stamp, so it has to wait in the queue for it, as a camera driver's cloud often
/// beats the odometry of the same instant.
Online online(const Scene& s, const drl::SpatialPipelineConfig& c, const drl::NodeConfig& n) {
  drl::SpatialNodeCore core(s.map, c, n);
  core.setInitialPose(s.start);
  struct Event {
    double time;
    int kind;  // 0 cloud, 1 transform: a cloud goes first at equal times
    std::size_t index;
  };
  std::vector<Event> events;
  for (std::size_t i = 0; i < s.data.transforms.size(); ++i)
    events.push_back({s.data.transforms[i].stamp, 1, i});
  const auto& frames = s.data.clouds.at(kTopic);
  for (std::size_t k = 0; k < frames.size(); ++k) events.push_back({frames[k].stamp, 0, k});
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    return a.time < b.time || (a.time == b.time && a.kind < b.kind);
  });
  Online out;
  drl::StampedCloud cloud;
  for (const Event& e : events) {
    if (e.kind == 1) {
      const drl::TransformSample& t = s.data.transforms[e.index];
      core.addTransform(t.parent, t.child, t.stamp, t.transform, t.is_static);
    } else {
      s.data.loadCloud(kTopic, e.index, cloud);
      core.addCloud(cloud.stamp, cloud.frame_id, cloud.cloud.points, e.time);
    }
    core.process([&](const drl::NodeUpdate& u) {
      ++out.updates;
      if (u.updated_cloud) {
        ++out.maps;
        out.map_stamps.push_back(u.report.stamp);
        if (u.updated_cloud->points != core.localizer().map().points)
          out.published_map_is_current = false;
      }
      CHECK(u.updated_grid == nullptr);
      if (!u.report.accepted()) return;
      out.accepted.push_back({u.report.stamp, u.report.pose});
      if (!u.map_to_odom || !(*u.map_to_odom * u.odometry).isApprox(u.report.pose, 1e-9))
        out.map_to_odom_consistent = false;
    });
  }
  out.counters = core.counters();
  return out;
}

}  // namespace

TEST_CASE("spatial node core: simulated depth clouds as messages give drl_localize_3d's poses") {
  const Scene& s = scene();
  const drl::SpatialPipelineConfig c = fastConfig();
  const auto reference = offline(s, c);
  const Online node = online(s, c, cameraNode());
  CHECK(reference.size() >= 14);
  REQUIRE(node.accepted.size() == reference.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < reference.size(); ++k) {
    REQUIRE(node.accepted[k].stamp == reference[k].stamp);
    worst = std::max(
        worst, (node.accepted[k].pose.matrix() - reference[k].pose.matrix()).cwiseAbs().maxCoeff());
  }
  INFO("largest difference of a pose matrix entry: " << worst);
  CHECK(worst == 0.0);  // the same computation on the same input: bit-identical
  CHECK(node.map_to_odom_consistent);
  CHECK(node.updates == 15);
  CHECK(node.counters.scans_dropped_uncovered == 0);
  CHECK(node.maps == 0);  // no map update configured: nothing to publish
}

TEST_CASE("spatial node core: the updated map is handed out at most every map_publish_period") {
  const Scene& s = scene();
  drl::SpatialPipelineConfig c = fastConfig();
  c.map_update.mode = drl::MapUpdateMode::PointsFull;
  c.localizer.map_update = {};  // no throttle: integrate every accepted cloud
  drl::NodeConfig n = cameraNode();
  n.map_publish_period = 0.2;  // 15 frames at 30 Hz: 0.47 s of data
  const Online node = online(s, c, n);
  CHECK(node.accepted.size() >= 14);
  CHECK(node.published_map_is_current);
  REQUIRE(node.maps >= 2);
  CHECK(node.maps <= 3);
  for (std::size_t k = 1; k < node.map_stamps.size(); ++k)
    CHECK(node.map_stamps[k] - node.map_stamps[k - 1] >= 0.2 - 1e-9);
  CHECK(node.counters.maps_published == node.maps);

  n.map_publish_period = 0.0;  // never
  CHECK(online(s, c, n).maps == 0);
}

TEST_CASE("spatial node core: uncovered clouds are dropped and counted, bad input refused") {
  const Scene& s = scene();
  drl::NodeConfig n = cameraNode();
  n.max_transform_wait = 0.1;
  drl::SpatialNodeCore core(s.map, fastConfig(), n);
  core.setInitialPose(s.start);
  const auto& frames = s.data.clouds.at(kTopic);
  drl::StampedCloud cloud;
  s.data.loadCloud(kTopic, 0, cloud);

  // A cloud in a frame no transform reaches waits, then is dropped once the transforms are
  // max_transform_wait past it.
  core.addCloud(cloud.stamp, "a_frame_nobody_publishes", cloud.cloud.points, 0.0);
  for (const drl::TransformSample& t : s.data.transforms)
    core.addTransform(t.parent, t.child, t.stamp, t.transform, t.is_static);
  std::size_t updates = 0;
  core.process([&](const drl::NodeUpdate&) { ++updates; });
  CHECK(updates == 0);
  CHECK(core.counters().scans_dropped_uncovered == 1);
  CHECK(core.counters().last_problem.find("a_frame_nobody_publishes") != std::string::npos);
  CHECK(core.queued() == 0);

  // Non-finite points (an organized cloud's holes) are left out; a non-finite stamp is
  // refused, counted.
  std::vector<Eigen::Vector3f> with_holes = cloud.cloud.points;
  const std::size_t finite = with_holes.size();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t k = 0; k < 100; ++k) with_holes.insert(with_holes.begin() + 3 * k, {nan, 0, 1});
  core.addCloud(cloud.stamp, cloud.frame_id, with_holes, 0.0);
  core.addCloud(nan, cloud.frame_id, with_holes, 0.0);
  CHECK(core.counters().scans_invalid == 1);
  std::uint32_t points_in = 0;
  bool accepted = false;
  core.process([&](const drl::NodeUpdate& u) {
    points_in = u.report.points_in;
    accepted = u.report.accepted();
  });
  CHECK(points_in == finite);
  CHECK(accepted);
  CHECK(frames.size() == 15);

  // The node does not smooth maps; it says so instead of ignoring the key.
  drl::SpatialPipelineConfig smoothing = fastConfig();
  smoothing.map.mls_radius = 0.05;
  CHECK_THROWS_WITH(drl::SpatialNodeCore(s.map, smoothing, n), Catch::Contains("map.mls_radius"));
  CHECK_THROWS_AS(core.setInitialPose(drl::Pose3(Eigen::Matrix4d::Constant(nan))), drl::Error);
}

}  // namespace test_spatial_node_core
