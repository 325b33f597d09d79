// 6 DoF global localization with no prior (paper section 2.3) from simulated Kinect frames of
// the ASL flying arena: each frame alone goes through the Localizer's global stage (PCL FPFH
// features + seeded RANSAC with pre-rejection, point-to-plane ICP refinement, validation and
// the rival check). The figures (success rate within 10 cm / 5 deg, time) are printed for the
// issue's note; the assertions: no wrong pose is ever accepted, and at least 90 % are found.

// Under AddressSanitizer Eigen's aligned allocator differs from the plain malloc of Debian's
// PCL libraries, and the feature code passes Eigen-allocated blocks across (see
// tests/test_pcl_global.cpp). Must precede the first Eigen include.
#include <drl/core/address_sanitizer.hpp>  // includes nothing: may precede Eigen
#if DRL_ADDRESS_SANITIZER && !defined(EIGEN_MALLOC_ALREADY_ALIGNED)
#define EIGEN_MALLOC_ALREADY_ALIGNED 1
#endif
#include <algorithm>
#include <catch2/catch.hpp>
#include <drl/adapters/pcl_feature_global.hpp>
#include <drl/adapters/pcl_io.hpp>
#include <drl/filters/random_sample.hpp>
#include <drl/filters/voxel_grid.hpp>
#include <drl/pipeline/localizer.hpp>
#include <drl/registration/icp_3d.hpp>
#include <drl/search/kdtree.hpp>
#include <drl/search/spatial_map.hpp>
#include <drl/sim/camera_trajectory.hpp>
#include <drl/sim/depth_camera.hpp>
#include <drl/sim/surfel_map.hpp>
#include <random>
#include <vector>

#include "test_support.hpp"

namespace test_feature_global_3d {

namespace {

using Map = drl::SpatialMap<drl::KdTree3>;
using Vec3 = Eigen::Vector3f;

/// Depth frame -> 5 cm voxel centroids -> at most 1500 of them (the tracking pipeline's kind
/// of preprocessing). The feature search builds its own coarser surface from these; the
/// refinement of every hypothesis costs linearly in them.
struct VoxelPreprocess {
  drl::VoxelGrid<3> grid{0.05f};
  drl::RandomSample sample{1500, 42};
  std::vector<Vec3> voxels;
  void apply(const std::vector<Vec3>& in, std::vector<Vec3>& out) {
    grid.filter(in, voxels);
    sample.filter(voxels, out);
  }
};

using Estimator = drl::FeatureGlobalEstimator<drl::descriptors::Fpfh>;
using GlobalLocalizer = drl::Localizer<
    drl::Policies<drl::WithMap<Map>, drl::WithPreprocessor<VoxelPreprocess>,
                  drl::WithTracking<drl::Icp3<drl::PointToPlane>>, drl::WithGlobal<Estimator>>>;

}  // namespace

TEST_CASE("6 DoF feature global localization from single simulated Kinect frames, no prior") {
  DRL_REQUIRE_SHARED(path, "datasets/asl_arena/flying_arena_map.ply");
  const drl::PointCloud cloud = drl::loadPointCloudFile(path);
  REQUIRE(cloud.hasNormals());
  Map map;
  map.points = cloud.points;
  map.normals = cloud.normals;
  map.build(0.3f);

  drl::Icp3Config icp;
  icp.max_iterations = 50;
  icp.max_time = 1e9;  // no wall-time cut: results must not depend on the machine's load
  drl::FeatureGlobalConfig features = drl::spatialFeatureGlobalConfig();
  drl::LocalizerConfig lc;
  GlobalLocalizer pristine(map, VoxelPreprocess{}, drl::Icp3<drl::PointToPlane>(icp),
                           drl::NoStage{}, Estimator(features), lc);

  // Frames along the simulated free-fly path (the tracking tests' path), every 20th of
  // 300 at 30 Hz: 15 views spread over the 10 s.
  const drl::sim::SurfelMap surfels = drl::sim::SurfelMap::fromCloud(cloud);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const auto& p : cloud.points) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  drl::sim::CameraTrajectoryOptions to;
  to.motion = drl::sim::CameraMotion::FreeFly;
  to.duration = 10.0;
  const drl::sim::CameraTrajectory path_gen(to, lo, hi);
  drl::sim::DepthCamera camera;
  std::mt19937_64 rng(5);
  drl::PointCloud frame;

  int frames = 0, success = 0, wrong = 0, ambiguous = 0;
  std::vector<double> ms;
  for (int k = 0; k < 300; k += 20) {
    const double t = k / 30.0;
    const drl::Pose3 map_T_optical = path_gen.pose(t) * drl::sim::opticalFromLink();
    const std::size_t n = camera.capture(surfels, map_T_optical, rng, frame);
    REQUIRE(n > 1000);
    GlobalLocalizer loc = pristine;  // no pose: the update runs the global stage
    const drl::UpdateReport r = loc.update(frame.points, drl::Pose3::Identity(), t);
    REQUIRE(drl::isFinite(r.pose));
    ++frames;
    ms.push_back(r.timings.total * 1e3);
    ambiguous += r.ambiguous();
    if (!r.accepted()) continue;
    const drl::Pose3 d = map_T_optical.inverse(Eigen::Isometry) * r.pose;
    const double et = d.translation().norm(), er = drl::rotationAngle(d.linear());
    if (et <= 0.10 && er <= drl::radians(5.0)) {
      ++success;
    } else {
      ++wrong;
      UNSCOPED_INFO("frame " << k << ": wrong pose accepted, " << et << " m, " << drl::degrees(er)
                             << " deg");
    }
  }
  std::sort(ms.begin(), ms.end());
  WARN("6 DoF feature global on simulated Kinect frames (flying arena, free-fly path): "
       << success << "/" << frames << " within 10 cm / 5 deg, " << wrong << " wrong accepted, "
       << ambiguous << " ambiguous; whole update median " << ms[ms.size() / 2] << " ms, max "
       << ms.back() << " ms; map features prepared in " << pristine.global.cacheReport().seconds
       << " s");
  CHECK(frames == 15);
  CHECK(wrong == 0);
  CHECK(success >= 13);  // measured 15/15 (2026-12-14); below 90 % is a regression
}

}  // namespace test_feature_global_3d
