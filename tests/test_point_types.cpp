// Point types through the traits (drl/core/point_traits.hpp, drl/core/cloud_traits.hpp):
//  (a) a map in UTM-like coordinates, offset by (500 000, 4 000 000, 0) m and given as
//      double-precision points, tracks in 6 DoF as accurately as the same map at the origin
//      (the Localizer's map origin: registration runs in float relative to it, poses cross
//      the API in double);
//  (b) per-point intensity reaches a Validator policy through the input cloud's traits.
// The 6 DoF run is the free-fly path of test_spatial_tracking.cpp, shortened to 60 frames at
// 160 x 120 so that it stays quick under AddressSanitizer.
#include <catch2/catch.hpp>
#include <cmath>
#include <drl/core/point_cloud.hpp>
#include <drl/core/point_traits.hpp>
#include <drl/eval/trajectory_evaluation.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/pipeline/spatial_localizer.hpp>
#include <drl/sim/camera_trajectory.hpp>
#include <drl/sim/depth_camera.hpp>
#include <drl/sim/random.hpp>
#include <drl/sim/surfel_map.hpp>
#include <string>
#include <vector>

#include "kinect_tracking_bounds.hpp"
#include "planar_scene.hpp"
#include "test_support.hpp"
#ifdef DRL_HAVE_PCL
#include <drl/adapters/pcl_io.hpp>
#endif

namespace test_point_types {
namespace {

/// A map point as a UTM map stores it: position in double, normal in float.
struct UtmPoint {
  Eigen::Vector3d position;
  Eigen::Vector3f normal;
};

}  // namespace
}  // namespace test_point_types

// A user's traits specialisation, at namespace scope as a user writes it.
template <>
struct drl::PointTraits<test_point_types::UtmPoint> {
  using Scalar = double;
  static constexpr int kDimension = 3;
  static const Eigen::Vector3d& position(const test_point_types::UtmPoint& p) { return p.position; }
  static const Eigen::Vector3f& normal(const test_point_types::UtmPoint& p) { return p.normal; }
};

namespace test_point_types {

static_assert(drl::Point3<UtmPoint> && drl::PointWithNormal<UtmPoint>);
static_assert(!drl::PointWithIntensity<UtmPoint>);
static_assert(drl::CloudWithNormals<std::vector<UtmPoint>>);
static_assert(std::is_same_v<drl::cloud_scalar_t<std::vector<UtmPoint>>, double>);
static_assert(std::is_same_v<drl::cloud_scalar_t<std::vector<Eigen::Vector3d>>, double>);
static_assert(std::is_same_v<drl::cloud_scalar_t<drl::PointCloud>, float>);
static_assert(!drl::Cloud<std::vector<Eigen::Vector2f>>);  // 2D points are not a cloud

#ifdef DRL_HAVE_PCL
namespace {

using Localizer = drl::SpatialLocalizer<>;
constexpr int kFrames = 60;

struct Run {
  drl::eval::EvaluationResult eval;
  int frames = 0, accepted = 0, lost = 0;
};

/// Frames 0 .. kFrames-1 of the free-fly path; the map frame is the arena's moved by `offset`,
/// the depth frames (sensor frame, so not offset) are given as double-precision points.
Run track(Localizer& loc, const drl::sim::SurfelMap& surfels, const Eigen::Vector3d& offset) {
  drl::sim::CameraTrajectoryOptions o;
  o.motion = drl::sim::CameraMotion::FreeFly;
  o.duration = 10.0;
  const drl::sim::CameraTrajectory path(o, surfels.min.cast<double>(), surfels.max.cast<double>());
  drl::sim::DepthCameraModel model = drl::sim::DepthCameraModel::kinect();
  model.width = 160;
  model.height = 120;
  drl::sim::DepthCamera camera(model);
  loc.preprocess.setSensorPose(drl::sim::opticalFromLink());
  const Eigen::Translation3d shift(offset);
  const double t0 = 100.0, rate = 30.0;
  loc.setPose(shift * path.pose(0.0) * drl::makePose3(0.02, -0.01, 0.01, 0.0, 0.01, 0.01), t0);
  Run r;
  drl::Trajectory estimate, truth;
  drl::PointCloud frame;
  std::vector<Eigen::Vector3d> cloud;  // double points, reused
  for (int k = 0; k < kFrames; ++k) {
    const double t = k / rate;
    const drl::Pose3 gt = shift * path.pose(t);
    auto rng = drl::sim::makeRng(1, static_cast<std::uint64_t>(k) + 1);
    camera.capture(surfels, path.pose(t) * drl::sim::opticalFromLink(), rng, frame);
    cloud.clear();
    for (const Eigen::Vector3f& p : frame.points) cloud.push_back(p.cast<double>());
    const drl::UpdateReport rep = loc.update(cloud, drl::Pose3::Identity(), t0 + t);
    ++r.frames;
    r.lost += rep.status == drl::Status::Lost;
    truth.push_back({t0 + t, gt});
    if (!rep.accepted()) continue;
    ++r.accepted;
    estimate.push_back({t0 + t, rep.pose});
  }
  drl::eval::EvaluationOptions eo;
  eo.mode = drl::eval::ErrorMode::Full6Dof;
  eo.sensor_updates = static_cast<std::size_t>(r.frames);
  if (!estimate.empty()) r.eval = drl::eval::evaluate(estimate, truth, eo);
  return r;
}

void checkRun(const Run& r, const char* name) {
  WARN(name << ": " << r.accepted << "/" << r.frames << " accepted, " << r.lost << " lost; error "
            << r.eval.translation.mean * 1e3 << " mm, " << drl::degrees(r.eval.rotation.mean)
            << " deg");
  drl::test::checkTrackedThroughout(r);
}

}  // namespace

TEST_CASE("6 DoF tracking with a double-precision map at UTM-like coordinates") {
  DRL_REQUIRE_SHARED(ply, "datasets/asl_arena/flying_arena_map.ply");
  const drl::PointCloud arena = drl::loadPointCloudFile(ply);
  REQUIRE(arena.hasNormals());
  const drl::sim::SurfelMap surfels = drl::sim::SurfelMap::fromCloud(arena);
  const drl::SpatialPipelineConfig cfg;
  const Eigen::Vector3d offset(500000.0, 4000000.0, 0.0);

  std::vector<UtmPoint> utm(arena.size());
  double float_loss = 0.0;  // what storing these coordinates in float would cost
  for (std::size_t i = 0; i < arena.size(); ++i) {
    utm[i] = {arena.points[i].cast<double>() + offset, arena.normals[i]};
    float_loss = std::max(float_loss,
                          (utm[i].position.cast<float>().cast<double>() - utm[i].position).norm());
  }
  CHECK(float_loss > 0.01);  // the premise: float cannot hold this map to millimetres

  SECTION("at the origin, float map (reference)") {
    Localizer loc = drl::makeSpatialLocalizer<Localizer>(arena, cfg);
    CHECK(loc.mapOrigin() == Eigen::Vector3d::Zero());
    checkRun(track(loc, surfels, Eigen::Vector3d::Zero()), "origin");
  }
  SECTION("offset by (500 000, 4 000 000, 0) m, double map and clouds") {
    Localizer loc = drl::makeSpatialLocalizer<Localizer>(utm, cfg);
    // The map origin is near the map, so the float points stay within the arena's extent.
    CHECK((loc.mapOrigin() - offset).norm() < 20.0);
    const Run r = track(loc, surfels, offset);
    checkRun(r, "offset");
    REQUIRE(loc.pose().has_value());
    CHECK((loc.pose()->translation() - offset).norm() < 20.0);  // reported in the UTM frame
  }
}
#endif

namespace {

/// A Validator policy that also reads the input cloud's intensity through its traits: it
/// rejects an otherwise good pose when the mean intensity is below a threshold (a stand-in
/// for e.g. checking reflective markers), and keeps what it saw for the test.
struct BrightEnough {
  float min_mean_intensity = 0.5f;
  mutable float last_mean_intensity = -1.0f;
  mutable int calls = 0;

  template <class Map, drl::Cloud C>
  drl::Validation validate(const drl::ValidationConfig& c, const drl::RegistrationResult& r,
                           const Map& map, const std::vector<typename Map::Vec>& source,
                           const drl::Pose3& guess, const std::optional<drl::Pose3>& last,
                           const C& input) const {
    drl::Validation v = drl::EuclideanValidator{}.validate(c, r, map, source, guess, last);
    ++calls;
    if constexpr (drl::CloudWithIntensity<C>) {
      if (drl::cloudHasIntensity(input) && drl::cloudSize(input) > 0) {
        double sum = 0.0;
        for (std::size_t i = 0; i < drl::cloudSize(input); ++i)
          sum += drl::CloudTraits<C>::intensity(input, i);
        last_mean_intensity = static_cast<float>(sum / static_cast<double>(drl::cloudSize(input)));
        if (last_mean_intensity < min_mean_intensity) v.accepted = false;
      }
    }
    return v;
  }
};

struct IntensityPolicies : drl::PlanarPolicies<> {
  using Validator = BrightEnough;
};
using IntensityLocalizer = drl::Localizer<IntensityPolicies>;

}  // namespace

TEST_CASE("intensity reaches the Validator policy through the cloud traits") {
  const auto segs = drl::test::roomSegments();
  const drl::OccupancyGrid grid = drl::test::rasterize(segs);
  drl::PlanarPipelineConfig cfg;
  cfg = drl::test::withoutWallTimeLimits(cfg);  // results must not depend on load
  IntensityLocalizer loc = drl::makePlanarLocalizer<IntensityLocalizer>(grid, cfg);
  const drl::Pose2 truth = drl::makePose2(3.5, 3.0, 0.2);
  loc.setPose(drl::toPose3(truth), 0.0);

  drl::PointCloud scan;
  scan.points = drl::test::scanFrom(segs, truth, 720, 0.005, 1);
  scan.intensities.assign(scan.size(), 0.8f);
  const drl::UpdateReport bright = loc.update(scan, drl::Pose3::Identity(), 0.1);
  CHECK(loc.validator.calls >= 1);
  CHECK(loc.validator.last_mean_intensity == Approx(0.8f));
  CHECK(bright.status == drl::Status::Tracking);

  scan.intensities.assign(scan.size(), 0.1f);  // same geometry, dark
  const drl::UpdateReport dark = loc.update(scan, drl::Pose3::Identity(), 0.2);
  CHECK(loc.validator.last_mean_intensity == Approx(0.1f));
  CHECK_FALSE(dark.accepted());
  CHECK(dark.validation.inlier_ratio > 0.9);  // the geometry alone would have passed
}

TEST_CASE("cloud traits keep each storage's precision and attributes") {
  // Eigen 3 x N in double: cloudPosition is exact at UTM magnitudes, cloudPoint is float.
  Eigen::Matrix<double, 3, Eigen::Dynamic> m(3, 2);
  m << 500000.123, 1.0, 4000000.456, 2.0, 0.789, 3.0;
  static_assert(std::is_same_v<drl::cloud_scalar_t<decltype(m)>, double>);
  CHECK(drl::cloudSize(m) == 2);
  CHECK(drl::cloudPosition(m, 0) == Eigen::Vector3d(500000.123, 4000000.456, 0.789));
  CHECK(drl::cloudPoint(m, 1) == Eigen::Vector3f(1.0f, 2.0f, 3.0f));
  // Double vectors: the same, through PointTraits of Eigen::Vector3d.
  const std::vector<Eigen::Vector3d> v{{500000.001, 4000000.002, 0.003}};
  CHECK(drl::cloudPosition(v, 0).x() == 500000.001);
  CHECK_FALSE(drl::cloudHasNormals(v));
  CHECK_FALSE(drl::cloudHasIntensity(v));
  // drl::PointCloud: intensities when there is one per point.
  drl::PointCloud c;
  c.points = {Eigen::Vector3f(1, 2, 3), Eigen::Vector3f(4, 5, 6)};
  CHECK_FALSE(drl::cloudHasIntensity(c));
  c.intensities = {0.25f, 0.75f};
  CHECK(drl::cloudHasIntensity(c));
  CHECK(drl::CloudTraits<drl::PointCloud>::intensity(c, 1) == 0.75f);
  const drl::PointCloud copy = drl::toPointCloud(c);
  CHECK(copy.intensities == c.intensities);
  // A user point type with normals: normals reach the cloud, in float.
  const std::vector<UtmPoint> u{{Eigen::Vector3d(1, 2, 3), Eigen::Vector3f(0, 0, 1)}};
  CHECK(drl::cloudHasNormals(u));
  CHECK(drl::CloudTraits<std::vector<UtmPoint>>::normal(u, 0) == Eigen::Vector3f(0, 0, 1));
}

}  // namespace test_point_types
