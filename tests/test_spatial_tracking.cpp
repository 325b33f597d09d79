// 6 DoF tracking accuracy of the ready-made SpatialLocalizer on simulated Kinect sequences of
// the ASL flying arena (640 x 480, 57 x 43 deg, 0.8 - 4 m, z^2 depth noise, 30 Hz): free-fly,
// translation and rotation paths of 300 frames each (drl/sim/camera_trajectory.hpp). Frames are
// rendered in memory, frame k with the same seed stream the drl_simulate_depth tool uses.
// Targets: mean error <= 5 mm and <= 0.15 deg on the free-fly and translation paths, never
// lost; on the rotation path (which turns away from the map) no accepted pose is wrong and
// tracking resumes when the map is back in view.
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <drl/adapters/yaml_spatial_config.hpp>
#include <drl/core/address_sanitizer.hpp>
#include <drl/eval/pose_consistency.hpp>
#include <drl/eval/statistics.hpp>
#include <drl/eval/trajectory_evaluation.hpp>
#include <drl/mapping/spatial_map_updater.hpp>
#include <drl/pipeline/spatial_localizer.hpp>
#include <drl/pipeline/spatial_slam.hpp>
#include <drl/search/kdtree.hpp>
#include <drl/sim/camera_trajectory.hpp>
#include <drl/sim/depth_camera.hpp>
#include <drl/sim/random.hpp>
#include <drl/sim/surfel_map.hpp>
#include <memory>
#include <string>
#include <vector>

#include "kinect_tracking_bounds.hpp"
#include "test_support.hpp"
#ifdef DRL_HAVE_PCL
#include <drl/adapters/pcl_io.hpp>
#endif

namespace test_spatial_tracking {

namespace {

using Localizer = drl::SpatialLocalizer<>;

struct PathRun {
  drl::eval::EvaluationResult eval;
  int frames = 0, accepted = 0, lost = 0, rejected = 0, recovered = 0;
  double max_accepted_translation = 0.0, max_accepted_rotation = 0.0;  // m, rad
  // Rotation path: frames with the map well in view, and how many of those were accepted.
  int in_view = 0, in_view_accepted = 0, out_of_view = 0, out_of_view_accepted = 0;
  int resumed = 0;  // out-of-view episodes after which a pose was accepted again
  double seconds = 0.0;
  drl::eval::NeesSummary nees{.dimension = 6};
};

drl::sim::DepthCameraModel cameraModel() {
  drl::sim::DepthCameraModel m = drl::sim::DepthCameraModel::kinect();
#if DRL_ADDRESS_SANITIZER
  // Under AddressSanitizer only: 160 x 120 frames (same field of view, 1/16 of the pixels) so
  // the three 300-frame sequences stay well under a minute. Release builds use 640 x 480.
  m.width = 160;
  m.height = 120;
#endif
  return m;
}

/// The 300 frames of `motion`'s path through localizer `start(first_cloud, true_pose, stamp)`
/// makes (the cloud is frame 0, in the camera's optical frame, for a SLAM start); `finish`
/// sees the localizer after the last frame.
template <class Start, class Finish>
PathRun runPath(const drl::sim::SurfelMap& surfels, drl::sim::CameraMotion motion, Start start,
                Finish finish) {
  drl::sim::CameraTrajectoryOptions o;
  o.motion = motion;
  o.duration = 10.0;
  const drl::sim::CameraTrajectory path(o, surfels.min.cast<double>(), surfels.max.cast<double>());
  drl::sim::DepthCamera camera(cameraModel());
  const double t0 = 100.0, rate = 30.0;
  drl::PointCloud cloud;
  {
    auto rng = drl::sim::makeRng(1, 1);
    camera.capture(surfels, path.pose(0.0) * drl::sim::opticalFromLink(), rng, cloud);
  }
  auto loc = start(cloud, path.pose(0.0), t0);
  PathRun r;
  drl::Trajectory estimate, truth;
  // A frame counts as "map in view" when it has at least a quarter of the pixels valid.
  const std::size_t in_view_points =
      static_cast<std::size_t>(cameraModel().width) * cameraModel().height / 4;
  const std::size_t out_view_points = in_view_points / 20;
  bool was_out = false;
  std::vector<double> update_ms;  // reported, not asserted (benchmarks measure speed)
  const auto started = std::chrono::steady_clock::now();
  for (int k = 0; k < 300; ++k) {
    const double t = k / rate;
    const drl::Pose3 gt = path.pose(t);
    auto rng = drl::sim::makeRng(1, static_cast<std::uint64_t>(k) + 1);
    const std::size_t n = camera.capture(surfels, gt * drl::sim::opticalFromLink(), rng, cloud);
    const drl::UpdateReport rep = loc.update(cloud, drl::Pose3::Identity(), t0 + t);
    update_ms.push_back(rep.timings.total * 1e3);
    ++r.frames;
    truth.push_back({t0 + t, gt});
    r.lost += rep.status == drl::Status::Lost;
    r.rejected += rep.status == drl::Status::Rejected;
    r.recovered += rep.status == drl::Status::Recovered;
    const bool in_view = n >= in_view_points, out_view = n < out_view_points;
    r.in_view += in_view;
    r.out_of_view += out_view;
    if (out_view) was_out = true;
    if (std::getenv("DRL_DEBUG_TRACK")) {  // per-frame trace for diagnosis
      const drl::Pose3 last = loc.pose().value_or(drl::Pose3::Identity());
      std::fprintf(stderr,
                   "%3d n=%6zu f=%5u %-9s %-9s %-24s reg=%s corr=%u gt-last: %.3f m %.2f deg "
                   "inl=%.2f rmse=%.4f\n",
                   k, n, rep.points_filtered, drl::toString(rep.status), drl::toString(rep.stage),
                   drl::rejectReasonsToString(rep.validation.reasons).c_str(),
                   drl::toString(rep.registration.termination), rep.registration.correspondences,
                   (last.inverse() * gt).translation().norm(),
                   drl::degrees(drl::rotationAngle((last.inverse() * gt).linear())),
                   rep.validation.inlier_ratio, rep.validation.inlier_rmse);
    }
    if (!rep.accepted()) continue;
    ++r.accepted;
    r.in_view_accepted += in_view;
    r.out_of_view_accepted += out_view;
    if (was_out && !out_view) {
      ++r.resumed;
      was_out = false;
    }
    estimate.push_back({t0 + t, rep.pose});
    constexpr int kAllAxes[6] = {0, 1, 2, 3, 4, 5};
    if (const auto v = drl::eval::nees(rep.pose, rep.covariance, gt, kAllAxes)) r.nees.add(*v);
    const drl::eval::PoseError e =
        drl::eval::poseError(t0 + t, rep.pose, gt, drl::eval::ErrorMode::Full6Dof);
    r.max_accepted_translation = std::max(r.max_accepted_translation, e.translation);
    r.max_accepted_rotation = std::max(r.max_accepted_rotation, e.rotation);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  finish(loc);
  drl::eval::EvaluationOptions eo;
  eo.mode = drl::eval::ErrorMode::Full6Dof;
  eo.sensor_updates = static_cast<std::size_t>(r.frames);
  if (!estimate.empty()) r.eval = drl::eval::evaluate(estimate, truth, eo);
  WARN(drl::sim::cameraMotionName(motion)
       << ": " << r.accepted << "/" << r.frames << " accepted (" << r.recovered << " recovered, "
       << r.rejected << " rejected, " << r.lost << " lost); error " << r.eval.translation.mean * 1e3
       << " +- " << r.eval.translation.std_dev * 1e3 << " mm (max "
       << r.max_accepted_translation * 1e3 << "), " << drl::degrees(r.eval.rotation.mean) << " +- "
       << drl::degrees(r.eval.rotation.std_dev) << " deg (max "
       << drl::degrees(r.max_accepted_rotation) << "); in view " << r.in_view_accepted << "/"
       << r.in_view << ", out of view " << r.out_of_view_accepted << "/" << r.out_of_view
       << ", resumed " << r.resumed << "; update median " << drl::eval::statistics(update_ms).median
       << " ms; " << r.seconds << " s incl. rendering; NEES mean " << r.nees.mean() << " over "
       << r.nees.count << ", 95 % bounds [" << r.nees.lowerBound() << ", " << r.nees.upperBound()
       << "]");
  return r;
}

/// runPath with the known map: the ready-made localizer started 2 cm and 1 deg off the truth,
/// as a user-given pose would be.
PathRun runPath(const drl::SpatialMap<drl::VoxelHash3>& map, const drl::sim::SurfelMap& surfels,
                const drl::SpatialPipelineConfig& cfg, drl::sim::CameraMotion motion) {
  const auto start = [&](const drl::PointCloud&, const drl::Pose3& truth, double stamp) {
    Localizer loc = drl::makeSpatialLocalizer<Localizer>(map, cfg);
    loc.preprocess.setSensorPose(
        drl::sim::opticalFromLink());  // cloud: optical frame; base: camera_link
    loc.setPose(truth * drl::makePose3(0.02, -0.01, 0.01, 0.0, 0.01, 0.01), stamp);
    return loc;
  };
  return runPath(surfels, motion, start, [](const Localizer&) {});
}

/// The reported covariance is the size of the actual error on a path that keeps the map in
/// view: the mean NEES lies within its 95 % chi-square bounds (6 DoF; with the pipeline's
/// default covariance.inflation, measured on these paths with the Kinect's 640 x 480 frames).
/// Under AddressSanitizer the frames have 1/16 of the pixels and the plain covariance is about
/// 3.5 times too small instead of 2.5 (docs/reliability.md): reported, not checked.
void checkConsistentCovariance(const PathRun& r) {
  INFO("NEES mean " << r.nees.mean() << " over " << r.nees.count << ", 95 % bounds ["
                    << r.nees.lowerBound() << ", " << r.nees.upperBound() << "]");
  CHECK(r.nees.count == static_cast<std::size_t>(r.accepted));
  if (cameraModel().width != drl::sim::DepthCameraModel::kinect().width) return;
  CHECK(r.nees.mean() >= r.nees.lowerBound());
  CHECK(r.nees.mean() <= r.nees.upperBound());
}

}  // namespace

// One test case per path, so that ctest runs them in parallel (each is its own process).
#ifdef DRL_HAVE_PCL
namespace {
struct Arena {
  drl::PointCloud cloud;
  drl::sim::SurfelMap surfels;
  drl::SpatialPipelineConfig cfg = drl::test::withoutWallTimeLimits(drl::SpatialPipelineConfig{});
  drl::SpatialMap<drl::VoxelHash3> map;  // the known map, built by arenaWithMap() only
};
/// The arena cloud and surfels, loaded once per process; nullptr (after a skip message)
/// without the shared datasets.
Arena* arena() {
  static std::unique_ptr<Arena> a = []() -> std::unique_ptr<Arena> {
    const std::string ply = drl::test::sharedPath("datasets/asl_arena/flying_arena_map.ply");
    if (ply.empty()) return nullptr;
    auto out = std::make_unique<Arena>();
    out->cloud = drl::loadPointCloudFile(ply);
    out->surfels = drl::sim::SurfelMap::fromCloud(out->cloud);
    return out;
  }();
  if (!a)
    WARN("SKIPPED: datasets/asl_arena/flying_arena_map.ply not found under " << DRL_SHARED_DIR);
  return a.get();
}
/// arena() with the known map's search structure built (the SLAM case starts from an empty
/// map and does not need it: the build is a sixth of its time under the sanitizers).
const Arena* arenaWithMap() {
  Arena* a = arena();
  if (a && a->map.empty()) a->map = drl::makeSpatialMap<drl::VoxelHash3>(a->cloud, a->cfg);
  return a;
}
}  // namespace

/// Tracks the camera along `motion` on the known arena map: tracked throughout, with a
/// covariance consistent with the error.
void checkTrackedOnKnownMap(drl::sim::CameraMotion motion) {
  const Arena* a = arenaWithMap();
  if (!a) return;
  REQUIRE(a->cloud.hasNormals());
  const PathRun r = runPath(a->map, a->surfels, a->cfg, motion);
  drl::test::checkTrackedThroughout(r);
  checkConsistentCovariance(r);
}

TEST_CASE("6 DoF tracking, simulated Kinect in the ASL arena: free-fly path") {
  checkTrackedOnKnownMap(drl::sim::CameraMotion::FreeFly);
}

// SLAM (paper section 2.6): the same free-fly path from an empty map. The first frame becomes
// the map at the true start pose (drl/pipeline/spatial_slam.hpp), every accepted frame adds its
// points far from the map (points-outliers, DRL's SLAM integration) and averages the returns
// near a map point into it (merge_limit). No loop closure: the error is the drift the
// integration lets accumulate. The maps are scored against the arena's surface: the distance
// of each point to the tangent plane of the nearest arena point. The first frame's voxel
// centroids carry the depth noise (about 12 mm mean at 0.8 - 4 m); merging brings the built
// map, with 300 frames of estimated poses in it, no worse than that seed at the true pose
// (without merging it is about 2 mm worse in the mean and 8 mm at p95, docs/map_update.md).
TEST_CASE("6 DoF SLAM, simulated Kinect in the ASL arena: free-fly path from an empty map") {
  const Arena* a = arena();
  if (!a) return;
  using SlamLocalizer = drl::Localizer<
      drl::Override<drl::SpatialPolicies<>, drl::WithMapUpdater<drl::SpatialMapUpdater>>>;
  // The documented SLAM parameters (examples/config/spatial_slam.yaml): points-outliers,
  // merge_limit 100 (returns near a point refine it, see below), 5000 points per cloud (the
  // map grows from the sampled clouds the tracker registers: more make new parts denser) and
  // a 35 mm inlier-RMSE bound (the built map carries the camera's noise). Measured over five
  // noise seeds: 6.6 - 9.0 mm mean error (2000 points: 7.8 - 10.2 mm; without merging 9.4 -
  // 11.0 mm).
  drl::SpatialPipelineConfig cfg = a->cfg;
  drl::loadSpatialConfig(DRL_SOURCE_DIR "/examples/config/spatial_slam.yaml", cfg);
  REQUIRE(cfg.map_update.points.merge_limit == 100u);
#if DRL_ADDRESS_SANITIZER
  // 160 x 120 frames: every pixel (instead of every fifth) so each voxel centroid still
  // averages several returns, as in the 640 x 480 frames (a seed of two-return centroids is
  // too noisy for the validator's inlier RMSE).
  cfg.preprocessing.stride = 1;
#endif
  drl::KdTree3 arena_points;
  arena_points.build(a->cloud.points, 1.0f);
  const auto map_error = [&](const std::vector<Eigen::Vector3f>& points) {
    std::vector<double> e;
    for (const Eigen::Vector3f& p : points) {
      const drl::Nearest n = arena_points.nearest(p);
      e.push_back(n.found() ? std::abs(a->cloud.normals[n.index].dot(p - a->cloud.points[n.index]))
                            : 1.0);
    }
    return drl::eval::statistics(std::move(e));
  };
  std::vector<Eigen::Vector3f> seed, built;  // the map at the start and after the last frame
  const auto start = [&](const drl::PointCloud& first, const drl::Pose3& truth, double stamp) {
    SlamLocalizer loc =
        drl::startSpatialSlam<SlamLocalizer>(first, drl::sim::opticalFromLink(), truth, stamp, cfg);
    seed = loc.map().points;
    return loc;
  };
  const PathRun r = runPath(a->surfels, drl::sim::CameraMotion::FreeFly, start,
                            [&](const SlamLocalizer& loc) { built = loc.map().points; });
  const drl::eval::ErrorStatistics s = map_error(seed), m = map_error(built);
  WARN("6 DoF SLAM, free-fly: seed map "
       << seed.size() << " points, error mean " << s.mean * 1e3 << " mm, p95 " << s.p95 * 1e3
       << " mm; built map " << built.size() << " points, error mean " << m.mean * 1e3 << " mm, p95 "
       << m.p95 * 1e3 << " mm, max " << m.max * 1e3 << " mm");
  CHECK(r.lost == 0);
  CHECK(r.accepted == r.frames);
  CHECK(r.eval.translation.mean <= 0.01);  // the bar for simulated 6 DoF SLAM
  CHECK(built.size() > seed.size());       // the map grew as the camera explored
  CHECK(m.mean <= s.mean);
  CHECK(m.p95 <= s.p95);
}

TEST_CASE("6 DoF tracking, simulated Kinect in the ASL arena: translation path") {
  checkTrackedOnKnownMap(drl::sim::CameraMotion::Translation);
}

TEST_CASE("6 DoF tracking, simulated Kinect in the ASL arena: rotation path, away and back") {
  const Arena* a = arenaWithMap();
  if (!a) return;
  const PathRun r = runPath(a->map, a->surfels, a->cfg, drl::sim::CameraMotion::Rotation);
  // The path does leave the map (otherwise this tests nothing) ...
  REQUIRE(r.out_of_view > 0);
  CHECK(r.out_of_view_accepted == 0);
  // ... no wrong pose is accepted meanwhile ...
  CHECK(r.max_accepted_translation <= 0.05);
  CHECK(r.max_accepted_rotation <= drl::radians(2.0));
  // ... and tracking resumes once the map is back in view.
  CHECK(r.resumed > 0);
  CHECK(r.in_view_accepted >= 0.9 * r.in_view);
}
#else
TEST_CASE("6 DoF tracking, simulated Kinect in the ASL arena") {
  WARN("SKIPPED: built without PCL (the PLY map needs drl::pcl)");
}
#endif

}  // namespace test_spatial_tracking
