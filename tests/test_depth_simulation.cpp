#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <drl/replay/dataset.hpp>
#include <drl/sim/camera_trajectory.hpp>
#include <drl/sim/depth_camera.hpp>
#include <drl/sim/depth_dataset_simulator.hpp>
#include <drl/sim/surfel_map.hpp>
#include <drl/sim/synthetic_scene.hpp>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "drl/filters/neighbour_grid.hpp"
#include "test_support.hpp"
#ifdef DRL_HAVE_PCL
#include <drl/adapters/pcl_io.hpp>
#endif

namespace test_depth_simulation {

namespace fs = std::filesystem;
using drl::sim::DepthCamera;
using drl::sim::DepthCameraModel;
using drl::sim::SurfelMap;

namespace {

drl::PointCloud floorCloud(float size, float spacing, float z = 0.0f) {
  drl::PointCloud c;
  drl::sim::addRectangle(c, Eigen::Vector3f(0, 0, z), Eigen::Vector3f(size, 0, 0),
                         Eigen::Vector3f(0, size, 0), Eigen::Vector3f::UnitZ(), spacing);
  return c;
}

/// Optical frame at `position` looking straight down (image x along map +x).
drl::Pose3 lookingDown(const Eigen::Vector3d& position) {
  drl::Pose3 p = drl::Pose3::Identity();
  p.linear() << 1, 0, 0,  //
      0, -1, 0,           //
      0, 0, -1;
  p.translation() = position;
  return p;
}

std::vector<Eigen::Vector3f> toMap(const drl::PointCloud& cloud, const drl::Pose3& pose) {
  std::vector<Eigen::Vector3f> out;
  const Eigen::Isometry3f p = pose.cast<float>();
  for (const auto& q : cloud.points) out.push_back(p * q);
  return out;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("depth camera: a floor seen from above renders on the plane, without holes") {
  const SurfelMap map = SurfelMap::fromCloud(floorCloud(4.0f, 0.02f));
  CHECK(map.medianRadius() == Approx(0.02f).epsilon(0.01));
  DepthCameraModel model;
  model.noise_k = 0.0f;
  DepthCamera camera(model);
  auto rng = drl::sim::makeRng(1, 1);
  drl::PointCloud cloud;
  const drl::Pose3 pose = lookingDown({2.0, 2.0, 1.5});
  // The 1.63 x 1.18 m footprint lies inside the 4 x 4 m floor: every pixel is valid.
  REQUIRE(camera.capture(map, pose, rng, cloud) == 640u * 480u);
  float worst = 0.0f;
  for (const auto& p : toMap(cloud, pose)) worst = std::max(worst, std::abs(p.z()));
  CHECK(worst < 1e-4f);
  // Pixel order: row-major, so the first point is the top-left pixel (x < 0, y < 0 optical).
  CHECK(cloud.points.front().x() < 0.0f);
  CHECK(cloud.points.front().y() < 0.0f);
  CHECK(cloud.points.back().x() > 0.0f);
  // Image corners see the field of view: x / z = tan(28.5 deg) at the image edge.
  CHECK(cloud.points.back().x() / cloud.points.back().z() ==
        Approx(std::tan(drl::radians(28.5)) * (639.0 / 640.0)).epsilon(1e-4));

  SECTION("with noise the points stay within a few sigma of the plane") {
    model.noise_k = 0.0028f;
    DepthCamera noisy(model);
    noisy.capture(map, pose, rng, cloud);
    const double sigma = 0.0028 * 1.5 * 1.5;
    double sum2 = 0.0;
    float worst_noisy = 0.0f;
    for (const auto& p : toMap(cloud, pose)) {
      worst_noisy = std::max(worst_noisy, std::abs(p.z()));
      sum2 += static_cast<double>(p.z()) * p.z();
    }
    CHECK(std::sqrt(sum2 / static_cast<double>(cloud.size())) == Approx(sigma).epsilon(0.02));
    CHECK(worst_noisy < 6.0 * sigma);
  }
  SECTION("too near and too far are invalid") {
    CHECK(camera.capture(map, lookingDown({2.0, 2.0, 0.7}), rng, cloud) == 0u);
    CHECK(camera.capture(map, lookingDown({2.0, 2.0, 4.2}), rng, cloud) == 0u);
    // Facing away from the floor: nothing at all.
    drl::Pose3 up = lookingDown({2.0, 2.0, 1.5});
    up.linear() =
        drl::Pose3(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX())).linear() *
        up.linear();
    CHECK(camera.capture(map, up, rng, cloud) == 0u);
  }
}

TEST_CASE("depth camera: a box occludes the floor behind it") {
  drl::PointCloud scene = floorCloud(4.0f, 0.02f);
  const drl::sim::SceneBox box{{1.8f, 1.8f, 0.0f}, {2.2f, 2.2f, 0.5f}};
  drl::sim::addBox(scene, box, 0.02f);
  const SurfelMap map = SurfelMap::fromCloud(scene);
  DepthCameraModel model;
  model.noise_k = 0.0f;
  DepthCamera camera(model);
  auto rng = drl::sim::makeRng(1, 1);
  drl::PointCloud cloud;
  // Seen obliquely from the side: the box top, one side face, and its shadow on the floor.
  drl::Pose3 pose = lookingDown({2.0, 2.0, 1.6});
  pose.translation().x() -= 0.8;
  pose.linear() =
      drl::Pose3(Eigen::AngleAxisd(drl::radians(-30.0), Eigen::Vector3d::UnitY())).linear() *
      pose.linear();
  camera.capture(map, pose, rng, cloud);
  std::size_t top = 0, side = 0, hidden_floor = 0;
  const Eigen::Vector3f eye = pose.translation().cast<float>();
  for (const auto& p : toMap(cloud, pose)) {
    const bool in_box_xy = p.x() > 1.8f + 1e-3f && p.x() < 2.2f - 1e-3f && p.y() > 1.8f + 1e-3f &&
                           p.y() < 2.2f - 1e-3f;
    if (std::abs(p.z() - 0.5f) < 1e-3f && in_box_xy) ++top;
    if (std::abs(p.x() - 1.8f) < 1e-3f && p.z() > 0.01f && p.z() < 0.5f) ++side;
    if (std::abs(p.z()) < 1e-3f) {
      // A floor point is hidden when the segment from the eye to it passes through the box.
      const Eigen::Vector3f d = p - eye;
      bool blocked = false;
      for (float s = 0.0f; s < 1.0f && !blocked; s += 0.002f) {
        const Eigen::Vector3f q = eye + s * d;
        blocked = q.x() > 1.81f && q.x() < 2.19f && q.y() > 1.81f && q.y() < 2.19f &&
                  q.z() > 0.01f && q.z() < 0.49f;
      }
      hidden_floor += blocked;
      CHECK(!in_box_xy);  // the floor under the box is never seen
    }
  }
  CHECK(top > 1000u);
  CHECK(side > 1000u);
  CHECK(hidden_floor == 0u);
}

TEST_CASE("depth camera: noise grows with z squared and is seeded") {
  DepthCameraModel model;
  model.width = 160;
  model.height = 120;
  model.noise_k = 0.002f;
  DepthCamera camera(model);
  const SurfelMap map = SurfelMap::fromCloud(floorCloud(8.0f, 0.04f));
  drl::PointCloud cloud;
  std::vector<double> sigma;
  for (double h : {1.0, 2.0, 3.5}) {
    auto rng = drl::sim::makeRng(7, 1);
    const drl::Pose3 pose = lookingDown({4.0, 4.0, h});
    REQUIRE(camera.capture(map, pose, rng, cloud) == 160u * 120u);
    double sum2 = 0.0;
    for (const auto& p : toMap(cloud, pose)) sum2 += static_cast<double>(p.z()) * p.z();
    sigma.push_back(std::sqrt(sum2 / static_cast<double>(cloud.size())));
    INFO("height " << h << " sigma " << sigma.back());
    CHECK(sigma.back() == Approx(0.002 * h * h).epsilon(0.05));
  }
  CHECK(sigma[2] / sigma[0] == Approx(3.5 * 3.5).epsilon(0.07));

  const drl::Pose3 pose = lookingDown({4.0, 4.0, 2.0});
  drl::PointCloud a, b, c;
  auto r1 = drl::sim::makeRng(3, 5), r2 = drl::sim::makeRng(3, 5), r3 = drl::sim::makeRng(4, 5);
  camera.capture(map, pose, r1, a);
  camera.capture(map, pose, r2, b);
  camera.capture(map, pose, r3, c);
  REQUIRE(a.size() == b.size());
  REQUIRE(a.size() == c.size());  // validity does not depend on the noise
  CHECK(a.points == b.points);
  CHECK(a.points != c.points);
}

TEST_CASE("camera trajectories respect speed limits and keep the map in view") {
  const SurfelMap map = SurfelMap::fromCloud(drl::sim::makeSyntheticScene(0.04f));
  drl::NeighbourGrid grid;
  grid.build(map.centers, 0.25f);
  DepthCameraModel model;
  model.width = 160;
  model.height = 120;
  DepthCamera camera(model);
  drl::PointCloud cloud;
  std::vector<drl::NeighbourGrid::Neighbour> nearest;
  for (auto motion : {drl::sim::CameraMotion::FreeFly, drl::sim::CameraMotion::Translation,
                      drl::sim::CameraMotion::Rotation}) {
    INFO(drl::sim::cameraMotionName(motion));
    drl::sim::CameraTrajectoryOptions o;
    o.motion = motion;
    o.duration = 10.0;
    const drl::sim::CameraTrajectory trajectory(o, map.min.cast<double>(), map.max.cast<double>());
    double mean_speed = 0.0, peak_rate = 0.0;
    trajectory.measure(mean_speed, peak_rate);
    CHECK(peak_rate <= drl::radians(30.0));
    double turned = 0.0, min_clearance = 1e9;
    std::size_t few_frames = 0, sparse_frames = 0, frames = 0;
    for (int k = 0; k < 300; k += 5, ++frames) {
      const drl::Pose3 pose = trajectory.pose(k / 30.0);
      turned = std::max(
          turned, drl::rotationAngle(trajectory.pose(0).linear().transpose() * pose.linear()));
      grid.knn(pose.translation().cast<float>(), 1, nearest);
      if (!nearest.empty())
        min_clearance = std::min(min_clearance, std::sqrt(double{nearest[0].first}));
      auto rng = drl::sim::makeRng(1, static_cast<std::uint64_t>(k));
      const std::size_t n = camera.capture(map, pose * drl::sim::opticalFromLink(), rng, cloud);
      few_frames += n < 160u * 120u / 10u;
      sparse_frames += n < 160u * 120u / 3u;
    }
    CHECK(min_clearance > 0.85);  // nothing nearer than the 0.8 m minimum range
    if (motion == drl::sim::CameraMotion::Rotation) {
      CHECK(mean_speed < 0.02);
      CHECK(turned > drl::radians(90.0));
      CHECK(few_frames > 3u);  // turned away from the map at times
      CHECK(few_frames < frames / 2);
    } else {
      CHECK(mean_speed == Approx(0.3).epsilon(0.01));
      CHECK(sparse_frames == 0u);  // the map stays in view
      if (motion == drl::sim::CameraMotion::Translation) CHECK(turned < drl::radians(3.0));
    }
  }
}

TEST_CASE("depth simulation of the ASL arena map: points per frame and speed") {
  DRL_REQUIRE_SHARED(ply, "datasets/asl_arena/flying_arena_map.ply");
#ifndef DRL_HAVE_PCL
  WARN("SKIPPED: built without PCL (the PLY map needs drl::pcl)");
  return;
#else
  const SurfelMap map = SurfelMap::fromCloud(drl::loadPointCloudFile(ply));
  CHECK(map.size() == 38144u);
  DepthCamera camera;
  drl::PointCloud cloud;
  auto rng = drl::sim::makeRng(1, 1);
  // Straight down from 2 m over the middle of the floor patch: the map fills the view.
  const Eigen::Vector3d mid = map.center().cast<double>();
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t down =
      camera.capture(map, lookingDown({mid.x(), mid.y(), map.min.z() + 2.0}), rng, cloud);
  const double frame_ms = secondsSince(t0) * 1000.0;
  WARN("arena, 2 m straight down: " << down << " valid points, rendered in " << frame_ms << " ms");
  CHECK(down > 250000u);

  for (auto motion : {drl::sim::CameraMotion::FreeFly, drl::sim::CameraMotion::Translation}) {
    drl::sim::CameraTrajectoryOptions o;
    o.motion = motion;
    const drl::sim::CameraTrajectory trajectory(o, map.min.cast<double>(), map.max.cast<double>());
    std::size_t min_points = 1u << 30, sum = 0, n = 0;
    const auto t1 = std::chrono::steady_clock::now();
    for (int k = 0; k < 300; k += 30, ++n) {
      camera.capture(map, trajectory.pose(k / 30.0) * drl::sim::opticalFromLink(), rng, cloud);
      min_points = std::min(min_points, cloud.size());
      sum += cloud.size();
    }
    WARN(drl::sim::cameraMotionName(motion)
         << " over the arena: " << sum / n << " points per frame on average, min " << min_points
         << ", " << secondsSince(t1) * 1000.0 / static_cast<double>(n) << " ms per frame");
    CHECK(min_points > 100000u);
  }
#endif
}

TEST_CASE("drl_simulate_depth writes a dataset that reads back") {
  const auto dir = drl::test::scratchDir("depth_simulation_tool");
  const std::string tool = drl::test::toolsDir() + "/drl_simulate_depth";
  REQUIRE(fs::exists(tool));
  const fs::path out = dir / "sim";
  const std::string cmd = "'" + tool + "' '" + out.string() +
                          "' --synthetic-map --frames 6 --resolution 160x120 --odometry "
                          "--png-every 5 --seed 3 > '" +
                          (dir / "log.txt").string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  INFO(readText(dir / "log.txt"));
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  CHECK(fs::exists(out / "preview" / "frame_000005.png"));

  const drl::Dataset ds = drl::readDataset(out.string());
  REQUIRE(ds.clouds.count("/camera/depth/points") == 1);
  const auto& frames = ds.clouds.at("/camera/depth/points");
  REQUIRE(frames.size() == 6);
  CHECK(frames[1].stamp - frames[0].stamp == Approx(1.0 / 30.0));
  CHECK(frames[0].frame_id == "camera_depth_optical_frame");
  REQUIRE(ds.ground_truth.size() == 6);
  CHECK(ds.ground_truth_frame == "map");
  REQUIRE(ds.odometry.count("/odom") == 1);
  CHECK(ds.odometry.at("/odom").size() == 6);

  drl::TransformBuffer tf;
  ds.fillTransformBuffer(tf);
  // The cloud, through tf and the ground truth, lands on the scene: the floor (z = 0) or a
  // box face, within the noise.
  drl::StampedCloud frame;
  ds.loadCloud("/camera/depth/points", 3, frame);
  CHECK(frame.cloud.size() > 160u * 120u / 2u);
  const drl::Pose3 link_optical = tf.lookup("camera_link", frame.frame_id, frame.stamp);
  const drl::Pose3 odom_link = tf.lookup("odom", "camera_link", frame.stamp);
  CHECK(drl::isFinite(odom_link));
  const drl::Pose3 map_optical = ds.ground_truth[3].pose * link_optical;
  const auto boxes = drl::sim::syntheticSceneBoxes();
  std::size_t off = 0;
  const auto in_map = toMap(frame.cloud, map_optical);
  for (std::size_t i = 0; i < in_map.size(); ++i) {
    const Eigen::Vector3f& p = in_map[i];
    const float z = frame.cloud.points[i].z();
    const float tol = 0.005f + 5.0f * 0.0019f * z * z;  // 5 sigma of the default noise
    bool on = std::abs(p.z()) < tol;
    for (const auto& b : boxes) {
      const Eigen::Vector3f lo = b.min.array() - tol, hi = b.max.array() + tol;
      on = on || ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all());
    }
    off += !on;
  }
  CHECK(off == 0u);

  const std::string info = readText(out / "simulation.txt");
  CHECK_THAT(info, Catch::Contains("initial_pose ") && Catch::Contains("motion free-fly"));
  std::istringstream ss(info.substr(info.find("initial_pose ") + 13));
  double x, y, z, roll, pitch, yaw;
  ss >> x >> y >> z >> roll >> pitch >> yaw;
  const drl::Pose3 initial = drl::makePose3(x, y, z, roll, pitch, yaw);
  CHECK((initial.matrix() - ds.ground_truth[0].pose.matrix()).cwiseAbs().maxCoeff() < 1e-6);

  SECTION("same seed, same data") {
    const fs::path again = dir / "again";
    const std::string cmd2 = "'" + tool + "' '" + again.string() +
                             "' --synthetic-map --frames 6 --resolution 160x120 --odometry "
                             "--seed 3 > /dev/null 2>&1";
    REQUIRE(std::system(cmd2.c_str()) == 0);
    for (const char* f : {"clouds/camera.depth.points/000004.bin", "ground_truth.tum", "tf.txt"}) {
      INFO(f);
      CHECK(readText(again / f) == readText(out / f));
    }
  }
  SECTION("bad options exit with status 2") {
    const std::string bad = "'" + tool + "' '" + (dir / "bad").string() +
                            "' --motion sideways > '" + (dir / "bad.txt").string() + "' 2>&1";
    const int s = std::system(bad.c_str());
    CHECK(WEXITSTATUS(s) == 2);
    CHECK_THAT(readText(dir / "bad.txt"), Catch::Contains("sideways"));
    CHECK(!fs::exists(dir / "bad" / "dataset.txt"));
  }
}

}  // namespace test_depth_simulation
