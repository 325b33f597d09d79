// drl_localize_3d's run function (examples/localize_3d_run.hpp, the object code drl_localize
// links) on a short simulated depth dataset of the built-in synthetic scene: a trajectory and
// diagnostics come out, bad input exits with 2.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <drl/sim/camera_trajectory.hpp>
#include <drl/sim/depth_dataset_simulator.hpp>
#include <drl/sim/random.hpp>
#include <drl/sim/synthetic_scene.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"
#ifdef DRL_HAVE_PCL
#include <drl/adapters/pcl_io.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/tum_trajectory.hpp>
#include <drl/search/kdtree.hpp>

#include "../examples/localize_planar.hpp"
#endif
#ifdef DRL_HAVE_OCTOMAP
#include <octomap/OcTree.h>
#endif

namespace test_localize_3d {

namespace {
#ifdef DRL_HAVE_PCL
int run(std::vector<std::string> args) {
  args.insert(args.begin(), "drl_localize_3d");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return drl::examples::runSpatialProgram(static_cast<int>(argv.size()), argv.data());
}

void writePly(const std::string& path, const drl::PointCloud& c) {
  std::ofstream out(path);
  out << "ply\nformat ascii 1.0\nelement vertex " << c.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty float normal_x\n"
         "property float normal_y\nproperty float normal_z\nend_header\n";
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3f n = c.hasNormals() ? c.normals[i] : Eigen::Vector3f::UnitZ();
    out << c.points[i].transpose() << " " << n.transpose() << "\n";
  }
}

struct PositionErrors {
  double mean = 0.0, worst = 0.0;
};

/// Position error of each pose of a TUM trajectory against the dataset's ground truth at the
/// nearest stamp; requires the 10 poses of the test's 10 clouds.
PositionErrors positionErrors(const std::string& tum, const std::string& dataset) {
  const drl::Trajectory estimated = drl::readTumTrajectory(tum);
  const drl::Trajectory truth = drl::readDataset(dataset).ground_truth;
  REQUIRE(estimated.size() == 10u);
  REQUIRE_FALSE(truth.empty());
  PositionErrors errors;
  for (const drl::StampedPose& e : estimated) {
    const auto closest = std::min_element(
        truth.begin(), truth.end(), [&](const drl::StampedPose& a, const drl::StampedPose& b) {
          return std::abs(a.stamp - e.stamp) < std::abs(b.stamp - e.stamp);
        });
    const double error = (e.pose.translation() - closest->pose.translation()).norm();
    errors.mean += error / static_cast<double>(estimated.size());
    errors.worst = std::max(errors.worst, error);
  }
  return errors;
}

/// How many of `points` have a point of `reference` within `distance`.
std::size_t pointsNear(const std::vector<Eigen::Vector3f>& points,
                       const std::vector<Eigen::Vector3f>& reference, float distance) {
  drl::KdTree<3> tree;
  tree.build(reference, distance);
  std::size_t near = 0;
  for (const Eigen::Vector3f& p : points) near += tree.nearest(p).found();
  return near;
}

/// The ICP stages' wall-time limits lifted (tracking stops at 50 ms by default): under the
/// sanitizers an update takes 30-50 ms on a slow machine, and a cut-off iteration count would
/// make the poses, and the maps built from them, depend on the machine's speed and load.
constexpr const char* kNoWallTimeLimit =
    "tracking:\n  max_time: 1.0e9\nrecovery:\n  max_time: 1.0e9\n";

/// A parameter file `file` in scratch directory `dir`: `text` without wall-time limits.
std::string testConfig(const std::string& dir, const std::string& file, const std::string& text) {
  return drl::test::writeScratchFile(dir, file, text + kNoWallTimeLimit);
}

std::size_t lines(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string l; std::getline(in, l);) n += !l.empty() && l[0] != '#';
  return n;
}
#endif
}  // namespace

TEST_CASE("drl_localize_3d replays a simulated depth dataset") {
#ifndef DRL_HAVE_PCL
  WARN("SKIPPED: built without PCL (maps are read through drl::pcl)");
#else
  // The scene, its map file and the simulated dataset are made once for the three sections
  // (Catch runs the test case body once per section).
  struct Setup {
    std::filesystem::path dir;
    std::string map, data, pose, fast;
  };
  static const Setup setup = [] {
    Setup st;
    st.dir = drl::test::scratchDir("localize_3d");
    const drl::PointCloud scene = drl::sim::makeSyntheticScene(0.02f);
    st.map = (st.dir / "scene.ply").string();
    writePly(st.map, scene);
    const drl::sim::SurfelMap surfels = drl::sim::SurfelMap::fromCloud(scene);
    drl::sim::CameraTrajectoryOptions o;
    const drl::sim::CameraTrajectory path(o, surfels.min.cast<double>(),
                                          surfels.max.cast<double>());
    drl::sim::DepthSimulationConfig c;
    c.frames = 10;
    c.camera.width = 160;  // small frames: this tests the program, not the accuracy
    c.camera.height = 120;
    st.data = (st.dir / "data").string();
    drl::sim::simulateDepthDataset(
        surfels, [&](double t) { return path.pose(t); }, c, st.data);
    const drl::Pose3 p0 = path.pose(0.0);
    const Eigen::Vector3d rpy = p0.linear().eulerAngles(2, 1, 0);
    std::ostringstream pose;
    pose.precision(12);
    pose << p0.translation().x() << " " << p0.translation().y() << " " << p0.translation().z()
         << " " << rpy[2] << " " << rpy[1] << " " << rpy[0];
    st.pose = pose.str();
    // The runs that test the program rather than the documented parameters use a 4 cm
    // nearest-point hash: 8 times fewer voxels to precompute under the sanitizers.
    st.fast = (st.dir / "fast.yaml").string();
    std::ofstream(st.fast) << "map:\n  search_resolution: 0.04\n" << kNoWallTimeLimit;
    return st;
  }();
  const auto& dir = setup.dir;
  const std::string &map = setup.map, &data = setup.data, &fast = setup.fast;
  std::ostringstream pose;
  pose << setup.pose;

  SECTION("drl_localize_3d writes a trajectory and diagnostics") {
    const std::string traj = (dir / "est.tum").string(), diag = (dir / "diag.csv").string();
    CHECK(run({"--dataset", data, "--map", map, "--initial-pose", pose.str(), "--trajectory", traj,
               "--diagnostics", diag, "--quiet", "--config",
               DRL_SOURCE_DIR "/examples/config/spatial_default.yaml"}) == 0);
    CHECK(lines(traj) == 10u);
    CHECK(lines(diag) == 11u);  // header + one row per cloud
  }

  SECTION("drl_localize runs the 6 DoF pipeline for a point-cloud map") {
    const std::string exe = std::string(DRL_BINARY_DIR) + "/examples/drl_localize";
    const std::string traj2 = (dir / "est2.tum").string();
    const std::string cmd = "'" + exe + "' --dataset '" + data + "' --map '" + map +
                            "' --initial-pose '" + pose.str() + "' --trajectory '" + traj2 +
                            "' --config '" + fast + "' --quiet > /dev/null";
    CHECK(std::system(cmd.c_str()) == 0);
    CHECK(lines(traj2) == 10u);
  }

  SECTION("--map-update points-full integrates the clouds and --save-map writes the map") {
    const std::string saved = (dir / "updated.pcd").string();
    CHECK(run({"--dataset", data, "--map", map, "--initial-pose", pose.str(), "--map-update",
               "points-full", "--save-map", saved, "--config", fast, "--quiet"}) == 0);
    const drl::PointCloud original = drl::loadPointCloudFile(map);
    const drl::PointCloud updated = drl::loadPointCloudFile(saved);
    // New points only where a cloud point's 2 cm voxel held no map point: more than the map,
    // far fewer than the 10 clouds' points.
    CHECK(updated.size() > original.size());
    CHECK(updated.size() < original.size() + 10u * 160u * 120u / 4u);
    CHECK(updated.hasNormals());
    // Every point of the loaded map is still there.
    CHECK(pointsNear(original.points, updated.points, 1e-4f) == original.size());
    // Occupancy: the voxels saved as an OctoMap file (this scene is static: the map's voxels
    // stay occupied); an OctoMap file needs the occupancy mode.
    const std::string bt = (dir / "updated.bt").string();
#ifdef DRL_HAVE_OCTOMAP
    CHECK(run({"--dataset", data, "--map", map, "--initial-pose", pose.str(), "--map-update",
               "occupancy", "--save-map", bt, "--config", fast, "--quiet"}) == 0);
    octomap::OcTree octree(0.05);
    REQUIRE(octree.readBinary(bt));
    std::size_t occupied = 0;
    for (auto it = octree.begin_leafs(); it != octree.end_leafs(); ++it)
      occupied += octree.isNodeOccupied(*it);
    CHECK(occupied > 1000u);  // the floor alone covers 8 000 voxels of 5 cm
    // The saved voxels as the map (their centres), with the validation scaled to the voxel
    // (a cloud point lies up to half a voxel from the nearest centre: measured inlier RMSE
    // 3.2 cm at 5 cm). Tracking stays within one voxel of the ground truth: the map is
    // quantised, and this scene's surfaces lie on voxel faces, the worst case (half a voxel
    // on each axis, 4.3 cm); a voxel misplaced by the loader would add a whole one.
    const std::string voxel_config =
        testConfig("localize_3d_voxel_map", "voxel_map.yaml",
                   "map:\n  search_resolution: 0.04\n"
                   "tracking_validation:\n  inlier_distance: 0.08\n  max_inlier_rmse: 0.04\n"
                   "recovery_validation:\n  inlier_distance: 0.08\n  max_inlier_rmse: 0.04\n");
    const std::string traj_bt = (dir / "est_bt.tum").string();
    CHECK(run({"--dataset", data, "--map", bt, "--initial-pose", pose.str(), "--trajectory",
               traj_bt, "--config", voxel_config, "--quiet"}) == 0);
    const PositionErrors bt_errors = positionErrors(traj_bt, data);
    const double worst = bt_errors.worst;
    INFO("worst position error against the .bt map: " << worst << " m");
    CHECK(worst < 0.05);
    std::ofstream(dir / "truncated.bt", std::ios::binary)
        << "# Octomap OcTree binary file\nid OcTree\nsize 5\nres 0.05\ndata\n\x03";
    CHECK(run({"--dataset", data, "--map", (dir / "truncated.bt").string(), "--initial-pose",
               pose.str()}) == 2);
    CHECK(run({"--dataset", data, "--map", map, "--initial-pose", pose.str(), "--map-update",
               "points-full", "--save-map", bt}) == 2);
#else
    CHECK(run({"--dataset", data, "--map", map, "--initial-pose", pose.str(), "--map-update",
               "occupancy", "--save-map", bt}) == 2);  // no OctoMap in this build
#endif
    const std::string occupancy = drl::test::writeScratchFile(
        "localize_3d_config", "occupancy.yaml", "map_update:\n  mode: occupancy\n  hit: 0.3\n");
    CHECK(run({"--dataset", data, "--map", map, "--initial-pose", pose.str(), "--config",
               occupancy}) == 2);  // hit must be > 0.5
    CHECK(run({"--dataset", data, "--map", map, "--initial-pose", pose.str(), "--save-map",
               saved}) == 2);
    CHECK(run({"--dataset", data, "--map", map, "--initial-pose", pose.str(), "--map-update",
               "points-full", "--save-map", (dir / "updated.xyz").string()}) == 2);
  }

  SECTION("map.mls_radius smooths a noisy map before tracking") {
    // The map's points moved along their normals by 1 cm of noise (a map built from depth
    // frames has thick walls). Measured: 4.0 mm mean position error against the clean map,
    // 8.9 mm against the noisy one, 3.5 mm against the noisy one smoothed.
    drl::PointCloud noisy = drl::loadPointCloudFile(map);
    auto rng = drl::sim::makeRng(11, 0);
    for (std::size_t i = 0; i < noisy.size(); ++i)
      noisy.points[i] +=
          0.01f * static_cast<float>(drl::sim::standardNormal(rng)) * noisy.normals[i];
    const std::string noisy_map = (dir / "noisy.ply").string();
    writePly(noisy_map, noisy);
    const std::string smooth = testConfig("localize_3d_mls", "mls.yaml",
                                          "map:\n  search_resolution: 0.04\n  mls_radius: 0.06\n");
    const auto mean_error = [&](const std::string& config) {
      const std::string traj = (dir / "mls.tum").string();
      CHECK(run({"--dataset", data, "--map", noisy_map, "--initial-pose", pose.str(), "--config",
                 config, "--trajectory", traj, "--quiet"}) == 0);
      return positionErrors(traj, data).mean;
    };
    const double raw = mean_error(fast), smoothed = mean_error(smooth);
    INFO("mean position error against the noisy map " << raw << " m, smoothed " << smoothed
                                                      << " m");
    CHECK(smoothed < 0.6 * raw);
    const std::string bad = drl::test::writeScratchFile("localize_3d_mls_bad", "mls_bad.yaml",
                                                        "map:\n  mls_radius: -0.1\n");
    CHECK(run({"--dataset", data, "--map", map, "--initial-pose", pose.str(), "--config", bad}) ==
          2);
  }

  SECTION("--slam builds the map from the first cloud and tracks in it") {
    // No map: the first cloud, at the true start pose, is the map; every accepted cloud adds
    // its points far from it and refines the points near it (merge_limit). Every pixel of the
    // small frames is used so each voxel centroid averages several returns. A map built from
    // depth frames carries their noise: the inlier RMSE against it is ~25 mm here, the
    // default bound, so the bound is examples/config/spatial_slam.yaml's 35 mm.
    const std::string slam =
        testConfig("localize_3d_slam", "slam.yaml",
                   "preprocessing:\n  stride: 1\nmap:\n  search_resolution: 0.04\n"
                   "map_update:\n  merge_limit: 100\n"
                   "tracking_validation:\n  max_inlier_rmse: 0.035\n"
                   "recovery_validation:\n  max_inlier_rmse: 0.035\n");
    const std::string traj = (dir / "slam.tum").string(), built = (dir / "slam.pcd").string();
    CHECK(run({"--dataset", data, "--slam", "--initial-pose", pose.str(), "--config", slam,
               "--trajectory", traj, "--save-map", built, "--quiet"}) == 0);
    const PositionErrors e = positionErrors(traj, data);
    INFO("SLAM position error mean " << e.mean << " m, worst " << e.worst << " m");
    CHECK(e.mean < 0.01);
    // The built map lies on the scene: its points near the scene's surface (its map file's
    // points, 2 cm apart), within the camera's noise (sigma 17 mm at 3 m in these frames;
    // measured: 91.5 % within 3 cm). A map placed at a wrong pose or in a wrong frame would
    // have most of its points farther.
    const drl::PointCloud map_built = drl::loadPointCloudFile(built);
    const drl::PointCloud scene = drl::loadPointCloudFile(map);
    REQUIRE(map_built.size() > 100u);
    CHECK(map_built.hasNormals());
    const std::size_t near_scene = pointsNear(map_built.points, scene.points, 0.05f);
    INFO(near_scene << " of " << map_built.size() << " built-map points within 5 cm of the scene");
    CHECK(near_scene >= 0.95 * static_cast<double>(map_built.size()));
    // drl_localize picks the 6 DoF program for --slam with --dimension 3.
    const std::string exe = std::string(DRL_BINARY_DIR) + "/examples/drl_localize";
    const std::string traj2 = (dir / "slam2.tum").string();
    const std::string cmd = "'" + exe + "' --dataset '" + data + "' --slam --dimension 3 " +
                            "--initial-pose '" + pose.str() + "' --trajectory '" + traj2 +
                            "' --config '" + slam + "' --quiet > /dev/null";
    CHECK(std::system(cmd.c_str()) == 0);
    CHECK(lines(traj2) == 10u);
    // --slam with a map, no map without --slam, and --dimension 2 in the 6 DoF program: refused.
    CHECK(run({"--dataset", data, "--slam", "--map", map}) == 2);
    CHECK(run({"--dataset", data, "--initial-pose", pose.str()}) == 2);
    CHECK(run({"--dataset", data, "--slam", "--dimension", "2"}) == 2);
    // MLS smooths a map file: with --slam it is refused, not ignored.
    const std::string mls = drl::test::writeScratchFile("localize_3d_slam_mls", "mls.yaml",
                                                        "map:\n  mls_radius: 0.06\n");
    CHECK(run({"--dataset", data, "--slam", "--config", mls}) == 2);
  }

  SECTION("bad input exits with 2") {
    CHECK(run({"--dataset", data, "--map", map}) == 2);                             // no pose
    CHECK(run({"--dataset", data, "--map", map, "--initial-pose", "1 2 3"}) == 2);  // 3 numbers
    CHECK(run({"--dataset", data, "--map", "map.yaml", "--initial-pose", pose.str()}) ==
          2);  // not a cloud
    CHECK(run({"--dataset", data, "--map", map, "--initial-pose", pose.str(), "--cloud-topic",
               "/x"}) == 2);
    CHECK(run({"--dataset", data, "--map", map, "--initial-pose", pose.str(), "--base-frame",
               "nope", "--config", fast}) == 2);
    CHECK(run({"--dataset", (dir / "missing").string(), "--map", map, "--initial-pose",
               pose.str()}) == 2);
    CHECK(run({"--dataset", data, "--map", map, "--initial-pose", pose.str(), "--frobnicate"}) ==
          2);
  }
#endif
}

}  // namespace test_localize_3d
