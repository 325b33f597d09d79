// drl's own 3D registration policies (Icp3 point-to-point / point-to-plane, Gicp, Ndt3) and the
// voxel-hash search, on synthetic scenes with exact ground truth and on the flying-arena map.
#include <catch2/catch.hpp>
#include <cmath>
#include <drl/pipeline/localizer.hpp>
#include <drl/registration/gicp.hpp>
#include <drl/registration/icp_3d.hpp>
#include <drl/registration/ndt.hpp>
#include <drl/search/kdtree.hpp>
#include <drl/search/spatial_map.hpp>
#include <drl/search/voxel_hash.hpp>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "registration_scenes.hpp"
#include "test_support.hpp"
#ifdef DRL_HAVE_PCL
#include <drl/adapters/pcl_io.hpp>
#endif

namespace test_registration_3d {

namespace {

using namespace registration_scenes;

drl::VoxelHash3 voxelHash(float resolution) {
  drl::VoxelHash3 v;
  v.resolution = resolution;
  return v;
}

drl::Icp3Config icpConfig() {
  drl::Icp3Config c;
  c.max_iterations = 100;
  c.max_time = 10.0;  // no wall-time cut in tests (sanitizer builds are slow)
  return c;
}
drl::GicpConfig gicpConfig() {
  drl::GicpConfig c;
  c.max_time = 10.0;
  return c;
}
drl::NdtConfig ndtConfig() {
  drl::NdtConfig c;
  c.max_time = 10.0;
  c.max_iterations = 100;
  return c;
}

/// Largest errors a recovery may leave: translation (m) and rotation (degrees).
struct Limits {
  double dt, dr_deg;
};

/// GICP and NDT, each prepared for `map`, recover `truth` from `guess` within their limits.
template <class Map>
void checkGicpAndNdtRecover(const Map& map, const std::vector<Vec3>& source,
                            const drl::Pose3& truth, const drl::Pose3& guess, Limits gicp_limits,
                            Limits ndt_limits) {
  drl::Gicp gicp(gicpConfig());
  gicp.prepare(map);
  checkRecovered("gicp", recover(gicp, map, source, truth, guess), gicp_limits.dt,
                 gicp_limits.dr_deg);
  drl::Ndt3 ndt(ndtConfig());
  ndt.prepare(map);
  checkRecovered("ndt", recover(ndt, map, source, truth, guess), ndt_limits.dt, ndt_limits.dr_deg);
}

}  // namespace

TEST_CASE("voxel hash agrees with the kd-tree up to its voxel quantisation") {
  const Scene s = roomCorner();
  const float max_d = 0.2f;
  drl::KdTree3 tree;
  tree.build(s.points, max_d);
  for (float res : {0.02f, 0.05f}) {
    drl::VoxelHash3 vh = voxelHash(res);
    vh.build(s.points, max_d);
    std::mt19937 rng(5);
    std::uniform_int_distribution<std::size_t> pick(0, s.points.size() - 1);
    std::normal_distribution<float> g(0.0f, 0.1f);
    int same = 0, both = 0;
    for (int k = 0; k < 20000; ++k) {
      const Vec3 q = s.points[pick(rng)] + Vec3(g(rng), g(rng), g(rng));
      const drl::Nearest a = tree.nearest(q), b = vh.nearest(q);
      if (b.found()) {
        // A stored point is a real map point at its exact distance, within range.
        REQUIRE(b.squared_distance == Approx((s.points[b.index] - q).squaredNorm()));
        REQUIRE(b.squared_distance <= max_d * max_d);
        REQUIRE(a.found());
        // At most one voxel diagonal further than the true nearest.
        REQUIRE(std::sqrt(b.squared_distance) <=
                std::sqrt(a.squared_distance) + std::sqrt(3.0f) * res + 1e-5f);
        ++both;
        same += a.index == b.index;
      } else if (a.found()) {
        // Missed only in the shell where the stored point is beyond the range.
        REQUIRE(std::sqrt(a.squared_distance) > max_d - std::sqrt(3.0f) * res);
      }
    }
    INFO("resolution " << res << ": same point as the kd-tree for " << same << " of " << both);
    CHECK(both > 15000);
    CHECK(same > (res < 0.03f ? 0.5 : 0.2) * both);
  }
  drl::VoxelHash3 vh = voxelHash(0.05f);
  vh.build(s.points, max_d);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  CHECK_FALSE(vh.nearest(Vec3(nan, 1.0f, 1.0f)).found());
  CHECK_FALSE(vh.nearest(Vec3(100.0f, 100.0f, 100.0f)).found());
  CHECK_FALSE(vh.nearest(Vec3(1e30f, 0.0f, 0.0f)).found());
  CHECK(vh.memoryBytes() > 0);
  drl::VoxelHash3 bad = voxelHash(0.0f);
  CHECK_THROWS_AS(bad.build(s.points, max_d), drl::Error);
}

TEST_CASE("3D policies recover a known SE(3) offset on a noise-free room corner") {
  const Scene s = roomCorner();
  const auto kd = makeMap(s, 0.3f);
  const auto vh = makeMap(s, 0.3f, voxelHash(0.02f));
  const auto source = sourceFrom(s, kSensor, 1500);
  const drl::Pose3 guess = kSensor * kOffset;
  REQUIRE(translationError(guess, kSensor) > 0.09);

  auto check = [&](const char* name, const Recovery& r, double max_dt, double max_dr) {
    checkRecovered(name, r, max_dt, max_dr);
    REPORT(name, r);
    CHECK(r.result.correspondences > 1000);
    CHECK(r.result.information.allFinite());
  };
  const drl::Icp3<drl::PointToPoint> p2p(icpConfig());
  const drl::Icp3<drl::PointToPlane> p2l(icpConfig());
  check("icp point-to-point, kd-tree", recover(p2p, kd, source, kSensor, guess), 0.005, 0.2);
  check("icp point-to-plane, kd-tree", recover(p2l, kd, source, kSensor, guess), 0.001, 0.05);
  check("icp point-to-plane, voxel hash", recover(p2l, vh, source, kSensor, guess), 0.005, 0.2);
  check("icp point-to-point, voxel hash", recover(p2p, vh, source, kSensor, guess), 0.005, 0.2);

  drl::Gicp gicp(gicpConfig());
  gicp.prepare(kd);
  check("gicp, kd-tree", recover(gicp, kd, source, kSensor, guess), 0.005, 0.2);
  drl::Gicp gicp_vh(gicpConfig());
  gicp_vh.prepare(vh);
  check("gicp, voxel hash", recover(gicp_vh, vh, source, kSensor, guess), 0.005, 0.2);

  // Not Direct1: the floor and walls lie on cell borders (z = 0, x = 0, y = 0), so half their
  // points fall into empty cells once the pose is a little off; Direct7 exists for that.
  for (auto nb : {drl::NdtNeighbourhood::Direct7, drl::NdtNeighbourhood::Direct27}) {
    drl::NdtConfig c = ndtConfig();
    c.neighbourhood = nb;
    drl::Ndt3 ndt(c);
    ndt.prepare(kd);
    CHECK(ndt.cellCount() > 100);
    INFO("ndt neighbourhood " << static_cast<int>(nb));
    check("ndt", recover(ndt, kd, source, kSensor, guess), 0.005, 0.2);
  }
}

TEST_CASE("3D policies recover the offset from a noisy source") {
  const Scene s = roomCorner();
  const auto kd = makeMap(s, 0.3f);
  const auto source = sourceFrom(s, kSensor, 2000, 0.01f, 11);  // 1 cm noise per axis
  const drl::Pose3 guess = kSensor * kOffset;
  // 2000 points averaging 1 cm noise: a few tenths of a millimetre is expected for ICP/GICP;
  // NDT's cell Gaussians (0.2 m) add a bias of a few millimetres.
  const drl::Icp3<drl::PointToPoint> p2p(icpConfig());
  const drl::Icp3<drl::PointToPlane> p2l(icpConfig());
  checkRecovered("icp point-to-point", recover(p2p, kd, source, kSensor, guess), 0.002, 0.1);
  checkRecovered("icp point-to-plane", recover(p2l, kd, source, kSensor, guess), 0.002, 0.1);
  checkGicpAndNdtRecover(kd, source, kSensor, guess, {0.002, 0.1}, {0.005, 0.25});
}

TEST_CASE("a single plane is reported Degenerate, not as a confident pose") {
  const Scene s = singlePlane();
  const auto kd = makeMap(s, 0.3f);
  const auto source = sourceFrom(s, kSensor, 1500);
  const drl::Pose3 guess = kSensor * kOffset;
  CHECK(drl::Icp3<drl::PointToPlane>(icpConfig()).align(kd, source, guess).termination ==
        drl::Termination::Degenerate);
  // Point-to-point judges it on the map normals too (its own information is regular here).
  CHECK(drl::Icp3<drl::PointToPoint>(icpConfig()).align(kd, source, guess).termination ==
        drl::Termination::Degenerate);
  drl::Gicp gicp(gicpConfig());
  gicp.prepare(kd);
  CHECK(gicp.align(kd, source, guess).termination == drl::Termination::Degenerate);
  drl::Ndt3 ndt(ndtConfig());
  ndt.prepare(kd);
  CHECK(ndt.align(kd, source, guess).termination == drl::Termination::Degenerate);

  // The full scene is not degenerate for any of them (see the recovery test); a noisy plane
  // (5 mm) still is.
  const auto noisy = sourceFrom(s, kSensor, 1500, 0.005f, 3);
  CHECK(drl::Icp3<drl::PointToPlane>(icpConfig()).align(kd, noisy, guess).termination ==
        drl::Termination::Degenerate);
  CHECK(gicp.align(kd, noisy, guess).termination == drl::Termination::Degenerate);
  CHECK(ndt.align(kd, noisy, guess).termination == drl::Termination::Degenerate);
}

TEST_CASE("3D policies reject empty, tiny and non-finite input without a NaN pose") {
  const Scene s = roomCorner();
  const auto kd = makeMap(s, 0.3f);
  const drl::Icp3<drl::PointToPoint> p2p(icpConfig());
  const drl::Icp3<drl::PointToPlane> p2l(icpConfig());
  drl::Gicp gicp(gicpConfig());
  gicp.prepare(kd);
  drl::Ndt3 ndt(ndtConfig());
  ndt.prepare(kd);
  const drl::Pose3 guess = kSensor * kOffset;
  const float nan = std::numeric_limits<float>::quiet_NaN();

  auto all = [&](const auto& map, const std::vector<Vec3>& source, const drl::Pose3& g,
                 auto&& expect) {
    const drl::RegistrationResult r[4] = {p2p.align(map, source, g), p2l.align(map, source, g),
                                          gicp.align(map, source, g), ndt.align(map, source, g)};
    for (int k = 0; k < 4; ++k) {
      INFO("policy " << k << ": " << drl::toString(r[k].termination));
      CHECK(expect(r[k]));
      CHECK(drl::isFinite(r[k].pose));
    }
  };
  using T = drl::Termination;
  SECTION("empty source") {
    all(kd, {}, guess, [](const auto& r) { return r.termination == T::InvalidInput; });
  }
  SECTION("empty map") {
    drl::SpatialMap<drl::KdTree3> empty;  // never built: build() refuses an empty map
    drl::Gicp g2;
    g2.prepare(empty);
    drl::Ndt3 n2;
    n2.prepare(empty);
    const auto source = sourceFrom(s, kSensor, 100);
    CHECK(p2p.align(empty, source, guess).termination == T::InvalidInput);
    CHECK(p2l.align(empty, source, guess).termination == T::InvalidInput);
    CHECK(g2.align(empty, source, guess).termination == T::InvalidInput);
    CHECK(n2.align(empty, source, guess).termination == T::InvalidInput);
  }
  SECTION("non-finite guess") {
    drl::Pose3 bad = guess;
    bad.translation().x() = nan;
    all(kd, sourceFrom(s, kSensor, 100), bad,
        [](const auto& r) { return r.termination == T::InvalidInput; });
  }
  SECTION("too few points") {
    all(kd, sourceFrom(s, kSensor, 5), guess, [](const auto& r) {
      return r.termination == T::TooFewCorrespondences || r.termination == T::InvalidInput;
    });
  }
  SECTION("only NaN points") {
    all(kd, std::vector<Vec3>(200, Vec3(nan, 0.0f, nan)), guess, [](const auto& r) {
      return r.termination == T::TooFewCorrespondences || r.termination == T::InvalidInput;
    });
  }
  SECTION("NaN and infinite points among good ones are skipped") {
    auto source = sourceFrom(s, kSensor, 1500);
    for (std::size_t i = 0; i < source.size(); i += 10) {
      source[i] =
          i % 20 ? Vec3(nan, 1.0f, 2.0f) : Vec3(std::numeric_limits<float>::infinity(), 0, 0);
    }
    all(kd, source, guess, [&](const auto& r) {
      return r.usable() && translationError(r.pose, kSensor) < 0.005 &&
             rotationError(r.pose, kSensor) < drl::radians(0.2);
    });
  }
  SECTION("a source far from the map has no correspondences") {
    all(kd, sourceFrom(s, kSensor, 500), drl::makePose3(50, 50, 50, 0, 0, 0),
        [](const auto& r) { return r.termination == T::TooFewCorrespondences; });
  }
  SECTION("point-to-plane needs map normals; GICP and NDT need prepare() for the map") {
    auto no_normals = makeMap(s, 0.3f);
    no_normals.normals.clear();
    CHECK(p2l.align(no_normals, sourceFrom(s, kSensor, 100), guess).termination == T::InvalidInput);
    const auto other = makeMap(singlePlane(), 0.3f);
    CHECK_THROWS_AS(gicp.align(other, sourceFrom(s, kSensor, 100), guess), drl::Error);
    CHECK_THROWS_AS(ndt.align(other, sourceFrom(s, kSensor, 100), guess), drl::Error);
    // A copy of the prepared map is the same map.
    const auto copy = kd;
    CHECK(gicp.align(copy, sourceFrom(s, kSensor, 500), guess).usable());
  }
}

TEST_CASE("3D policies recover a known offset on the flying-arena map") {
#ifndef DRL_HAVE_PCL
  WARN("SKIPPED: needs PCL to read the PLY map");
#else
  DRL_REQUIRE_SHARED(path, "datasets/asl_arena/flying_arena_map.ply");
  const drl::PointCloud cloud = drl::loadPointCloudFile(path);
  REQUIRE(cloud.size() == 38144);
  REQUIRE(cloud.hasNormals());
  const Scene s = sceneOf(cloud);
  const auto kd = makeMap(s, 0.3f);
  const auto vh = makeMap(s, 0.3f, voxelHash(0.02f));
  // The arena is 2.6 x 4.3 x 1.6 m: a sensor in its middle, 1500 map points as the scan.
  const drl::Pose3 sensor = drl::makePose3(2.6, -0.2, 0.8, 0.03, 0.05, 1.1);
  const auto source = sourceFrom(s, sensor, 1500, 0.0f, 21);
  const drl::Pose3 guess = sensor * kOffset;
  const drl::Icp3<drl::PointToPoint> p2p(icpConfig());
  const drl::Icp3<drl::PointToPlane> p2l(icpConfig());
  checkRecovered("icp point-to-point, kd-tree", recover(p2p, kd, source, sensor, guess), 0.005,
                 0.2);
  checkRecovered("icp point-to-plane, kd-tree", recover(p2l, kd, source, sensor, guess), 0.005,
                 0.2);
  checkRecovered("icp point-to-plane, voxel hash", recover(p2l, vh, source, sensor, guess), 0.005,
                 0.2);
  checkGicpAndNdtRecover(kd, source, sensor, guess, {0.005, 0.2}, {0.005, 0.2});
#endif
}

namespace {
struct PassThrough3 {
  void apply(const std::vector<Vec3>& in, std::vector<Vec3>& out) const { out = in; }
};
}  // namespace

TEST_CASE("the Localizer prepares GICP / NDT stages for its map and tracks in 6 DoF") {
  const Scene s = roomCorner();
  using Map = drl::SpatialMap<drl::KdTree3>;
  drl::Localizer<drl::Policies<drl::WithMap<Map>, drl::WithPreprocessor<PassThrough3>,
                               drl::WithTracking<drl::Gicp>, drl::WithRecovery<drl::Ndt3>>>
      loc(makeMap(s, 0.3f), PassThrough3{}, drl::Gicp(gicpConfig()), drl::Ndt3(ndtConfig()));
  drl::Localizer<drl::Policies<drl::WithMap<Map>, drl::WithPreprocessor<PassThrough3>,
                               drl::WithTracking<drl::Icp3<drl::PointToPlane>>>>
      icp_loc(makeMap(s, 0.3f), PassThrough3{}, drl::Icp3<drl::PointToPlane>(icpConfig()));
  const drl::Pose3 start = kSensor * kOffset;
  loc.setPose(start, 0.0);
  icp_loc.setPose(start, 0.0);
  const auto scan = sourceFrom(s, kSensor, 1500);
  auto check = [&](const drl::UpdateReport& report) {
    INFO(drl::toString(report.status)
         << ", registration " << drl::toString(report.registration.termination));
    CHECK(report.status == drl::Status::Tracking);
    CHECK(translationError(report.pose, kSensor) < 0.005);
    CHECK(rotationError(report.pose, kSensor) < drl::radians(0.2));
    // 6 DoF covariance from the point-to-plane information: finite, positive.
    CHECK(report.covariance.allFinite());
    CHECK(report.covariance.diagonal().minCoeff() >= 0.0);
  };
  check(loc.update(scan, drl::Pose3::Identity(), 0.1));
  check(icp_loc.update(scan, drl::Pose3::Identity(), 0.1));
}

}  // namespace test_registration_3d
