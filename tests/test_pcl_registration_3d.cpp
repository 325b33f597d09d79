// PCL-backed registration policies (drl/adapters/pcl_registration_wrapper.hpp) through drl's
// interface, on the synthetic room corner of registration_scenes.hpp and on the flying-arena map.
// Kept in its own executable: pcl/registration headers are slow to compile.
// clang-format off
// First, before anything that includes Eigen: see the header's note on GCC 12 warnings.
#include <drl/adapters/pcl_gicp.hpp>
#include <drl/adapters/pcl_icp_point_to_plane.hpp>
#include <drl/adapters/pcl_ndt.hpp>
// clang-format on

#include <catch2/catch.hpp>
#include <cmath>
#include <drl/adapters/pcl_io.hpp>
#include <drl/search/kdtree.hpp>
#include <drl/search/spatial_map.hpp>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "registration_scenes.hpp"
#include "test_support.hpp"

namespace test_pcl_registration_3d {

namespace {

using namespace registration_scenes;

}  // namespace

TEST_CASE("PCL-backed policies recover a known SE(3) offset on a noise-free room corner") {
  const Scene s = roomCorner();
  const auto kd = makeMap(s, 0.3f);
  const auto source = sourceFrom(s, kSensor, 1500);
  const drl::Pose3 guess = kSensor * kOffset;
  auto check = [&](const char* name, auto policy, double max_dt, double max_dr) {
    policy.prepare(kd);
    const Recovery r = recover(policy, kd, source, kSensor, guess);
    checkRecovered(name, r, max_dt, max_dr);
    REPORT(name, r);
    CHECK(r.result.correspondences > 1000);
  };
  check("pcl icp", drl::PclIcp(), 0.005, 0.2);
  check("pcl icp point-to-plane", drl::PclIcpPointToPlane(), 0.005, 0.2);
  check("pcl gicp", drl::PclGicp(), 0.005, 0.2);
  check("pcl ndt", drl::PclNdt(), 0.005, 0.2);
}

TEST_CASE("PCL-backed policies report a single plane as Degenerate") {
  const Scene s = singlePlane();
  const auto kd = makeMap(s, 0.3f);
  const auto source = sourceFrom(s, kSensor, 1500);
  const drl::Pose3 guess = kSensor * kOffset;
  auto check = [&](const char* name, auto policy) {
    policy.prepare(kd);
    const drl::RegistrationResult r = policy.align(kd, source, guess);
    INFO(name << ": " << drl::toString(r.termination));
    CHECK(r.termination == drl::Termination::Degenerate);
    CHECK(drl::isFinite(r.pose));
  };
  check("pcl icp", drl::PclIcp());
  check("pcl icp point-to-plane", drl::PclIcpPointToPlane());
  check("pcl gicp", drl::PclGicp());
  check("pcl ndt", drl::PclNdt());
}

TEST_CASE("PCL-backed policies reject bad input without a NaN pose") {
  const Scene s = roomCorner();
  const auto kd = makeMap(s, 0.3f);
  const drl::Pose3 guess = kSensor * kOffset;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  using T = drl::Termination;
  auto check = [&](const char* name, auto policy) {
    INFO(name);
    // align() before prepare() is a usage error.
    CHECK_THROWS_AS(policy.align(kd, sourceFrom(s, kSensor, 100), guess), drl::Error);
    policy.prepare(kd);
    CHECK(policy.align(kd, {}, guess).termination == T::InvalidInput);
    drl::Pose3 bad = guess;
    bad.translation().y() = nan;
    const auto r_bad = policy.align(kd, sourceFrom(s, kSensor, 100), bad);
    CHECK(r_bad.termination == T::InvalidInput);
    CHECK(drl::isFinite(r_bad.pose));
    CHECK(policy.align(kd, sourceFrom(s, kSensor, 5), guess).termination ==
          T::TooFewCorrespondences);
    const auto r_nan = policy.align(kd, std::vector<Vec3>(100, Vec3(nan, nan, 0)), guess);
    CHECK(r_nan.termination == T::TooFewCorrespondences);
    CHECK(drl::isFinite(r_nan.pose));
    auto source = sourceFrom(s, kSensor, 1500);
    for (std::size_t i = 0; i < source.size(); i += 10) source[i] = Vec3(nan, 0.0f, 1.0f);
    const Recovery r = recover(policy, kd, source, kSensor, guess);
    REPORT("with NaN points", r);
    CHECK(r.result.usable());
    CHECK(r.dt < 0.005);
    drl::SpatialMap<drl::KdTree3> empty;
    policy.prepare(empty);
    CHECK(policy.align(empty, sourceFrom(s, kSensor, 100), guess).termination == T::InvalidInput);
  };
  check("pcl icp", drl::PclIcp());
  check("pcl icp point-to-plane", drl::PclIcpPointToPlane());
  check("pcl gicp", drl::PclGicp());
  check("pcl ndt", drl::PclNdt());
}

TEST_CASE("PCL-backed policies recover a known offset on the flying-arena map") {
  DRL_REQUIRE_SHARED(path, "datasets/asl_arena/flying_arena_map.ply");
  const drl::PointCloud cloud = drl::loadPointCloudFile(path);
  REQUIRE(cloud.hasNormals());
  const Scene s = sceneOf(cloud);
  const auto kd = makeMap(s, 0.3f);
  const drl::Pose3 sensor = drl::makePose3(2.6, -0.2, 0.8, 0.03, 0.05, 1.1);
  const auto source = sourceFrom(s, sensor, 1500, 0.0f, 21);
  const drl::Pose3 guess = sensor * kOffset;
  auto check = [&](const char* name, auto policy, double max_dt, double max_dr) {
    policy.prepare(kd);
    checkRecovered(name, recover(policy, kd, source, sensor, guess), max_dt, max_dr);
  };
  check("pcl icp", drl::PclIcp(), 0.005, 0.2);
  check("pcl icp point-to-plane", drl::PclIcpPointToPlane(), 0.005, 0.2);
  check("pcl gicp", drl::PclGicp(), 0.005, 0.2);
  check("pcl ndt", drl::PclNdt(), 0.005, 0.2);
}

}  // namespace test_pcl_registration_3d
