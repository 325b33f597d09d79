// PCL-backed registration policies (drl/adapters/pcl_registration.hpp) through drl's interface,
// on the synthetic room corner of test_registration_3d.cpp and on the flying-arena map. Kept in
// its own executable: pcl/registration headers are slow to compile.
// clang-format off
// First, before anything that includes Eigen: see the header's note on GCC 12 warnings.
#include <drl/adapters/pcl_registration.hpp>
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

#include "test_support.hpp"

namespace {

using Vec3 = Eigen::Vector3f;

// The scene helpers below are the same as in test_registration_3d.cpp.
struct Scene {
  std::vector<Vec3> points, normals;
  std::mt19937 rng{1234};
};

/// Samples the rectangle o + a u + b v (a, b in [0, 1]) with normal n: one random point per
/// h x h cell (stratified). An exactly regular lattice is avoided on purpose: against a
/// lattice, point-to-point ICP from a subset of its own points has lattice-aligned fixed points
/// (about 1 cm / 0.5 degrees for the offset used here), which scanned maps do not have.
void addRect(Scene& s, const Vec3& o, const Vec3& u, const Vec3& v, const Vec3& n, float h) {
  const int nu = std::max(1, static_cast<int>(std::round(u.norm() / h)));
  const int nv = std::max(1, static_cast<int>(std::round(v.norm() / h)));
  std::uniform_real_distribution<float> jitter(0.0f, 1.0f);
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const float a = (static_cast<float>(i) + jitter(s.rng)) / static_cast<float>(nu);
      const float b = (static_cast<float>(j) + jitter(s.rng)) / static_cast<float>(nv);
      s.points.push_back(o + u * a + v * b);
      s.normals.push_back(n.normalized());
    }
  }
}

/// A box standing on the floor: centre (cx, cy), half sizes (a, b), height hz, yaw.
void addBox(Scene& s, float cx, float cy, float a, float b, float hz, float yaw, float h) {
  const Vec3 ex(std::cos(yaw), std::sin(yaw), 0.0f), ey(-std::sin(yaw), std::cos(yaw), 0.0f);
  const Vec3 ez = Vec3::UnitZ(), c(cx, cy, 0.0f);
  addRect(s, c + a * ex - b * ey, 2 * b * ey, hz * ez, ex, h);
  addRect(s, c - a * ex - b * ey, 2 * b * ey, hz * ez, -ex, h);
  addRect(s, c - a * ex + b * ey, 2 * a * ex, hz * ez, ey, h);
  addRect(s, c - a * ex - b * ey, 2 * a * ex, hz * ez, -ey, h);
  addRect(s, c - a * ex - b * ey + hz * ez, 2 * a * ex, 2 * b * ey, ez, h);
}

/// Fibonacci-sampled sphere (outward normals).
void addSphere(Scene& s, const Vec3& c, float r, float h) {
  const int n = static_cast<int>(4.0 * std::numbers::pi * r * r / (h * h));
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n, rho = std::sqrt(1.0 - z * z), phi = golden * i;
    const Vec3 d(static_cast<float>(rho * std::cos(phi)), static_cast<float>(rho * std::sin(phi)),
                 static_cast<float>(z));
    s.points.push_back(c + r * d);
    s.normals.push_back(d);
  }
}

/// A room corner: floor, two walls, two boxes, a sphere and a ramp (about 38 k points at
/// 2.5 cm), so every motion is constrained and the geometry is varied.
Scene roomCorner(float h = 0.025f) {
  Scene s;
  addRect(s, Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0, 3, 0), Vec3::UnitZ(), h);
  addRect(s, Vec3(0, 0, 0), Vec3(0, 3, 0), Vec3(0, 0, 2), Vec3::UnitX(), h);
  addRect(s, Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0, 0, 2), Vec3::UnitY(), h);
  addBox(s, 1.6f, 1.1f, 0.25f, 0.2f, 0.45f, 0.4f, h);
  addBox(s, 0.8f, 2.2f, 0.15f, 0.15f, 0.8f, -0.2f, h);
  addSphere(s, Vec3(2.3f, 2.2f, 0.6f), 0.3f, h);
  // A ramp tilted 30 degrees about x (a normal with a y component off every wall's).
  const float c = std::cos(0.5236f), sn = std::sin(0.5236f);
  addRect(s, Vec3(2.0f, 0.5f, 0.0f), Vec3(0.6f, 0, 0), Vec3(0, 0.6f * c, 0.6f * sn),
          Vec3(0, -sn, c), h);
  return s;
}

Scene singlePlane(float h = 0.025f) {
  Scene s;
  addRect(s, Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0, 3, 0), Vec3::UnitZ(), h);
  return s;
}

template <class Search = drl::KdTree3>
drl::SpatialMap<Search> makeMap(const Scene& s, float max_distance, Search search = {}) {
  drl::SpatialMap<Search> m;
  m.points = s.points;
  m.normals = s.normals;
  m.search = std::move(search);
  m.build(max_distance);
  return m;
}

/// n random map points seen from `sensor` (in the sensor frame), with Gaussian noise.
std::vector<Vec3> sourceFrom(const Scene& s, const drl::Pose3& sensor, std::size_t n,
                             float noise = 0.0f, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, s.points.size() - 1);
  std::normal_distribution<float> g(0.0f, 1.0f);
  const Eigen::Isometry3f inv = sensor.inverse(Eigen::Isometry).cast<float>();
  std::vector<Vec3> out;
  for (std::size_t k = 0; k < n; ++k) {
    Vec3 p = s.points[pick(rng)];
    if (noise > 0.0f) p += noise * Vec3(g(rng), g(rng), g(rng));
    out.push_back(inv * p);
  }
  return out;
}

double translationError(const drl::Pose3& a, const drl::Pose3& b) {
  return (a.translation() - b.translation()).norm();
}
double rotationError(const drl::Pose3& a, const drl::Pose3& b) {
  return drl::rotationAngle(a.linear().transpose() * b.linear());
}

const drl::Pose3 kSensor = drl::makePose3(1.3, 1.4, 0.9, 0.05, -0.04, 0.7);
// 0.1 m and ~5.4 degrees over mixed axes, z/roll/pitch included.
const drl::Pose3 kOffset =
    drl::makePose3(0.06, -0.05, 0.06, drl::radians(3.0), drl::radians(-2.5), drl::radians(3.5));

struct Recovery {
  drl::RegistrationResult result;
  double dt, dr;
};

template <class Policy, class Map>
Recovery recover(const Policy& policy, const Map& map, const std::vector<Vec3>& source,
                 const drl::Pose3& truth, const drl::Pose3& guess) {
  Recovery r{policy.align(map, source, guess), 0.0, 0.0};
  r.dt = translationError(r.result.pose, truth);
  r.dr = rotationError(r.result.pose, truth);
  return r;
}

#define REPORT(name, r)                                                                            \
  INFO(name << ": " << drl::toString((r).result.termination) << " after " << (r).result.iterations \
            << " iterations, " << (r).result.correspondences << " matches, rmse "                  \
            << (r).result.rmse << ", error " << (r).dt * 1000 << " mm / " << drl::degrees((r).dr)  \
            << " deg")

}  // namespace

TEST_CASE("PCL-backed policies recover a known SE(3) offset on a noise-free room corner") {
  const Scene s = roomCorner();
  const auto kd = makeMap(s, 0.3f);
  const auto source = sourceFrom(s, kSensor, 1500);
  const drl::Pose3 guess = kSensor * kOffset;
  auto check = [&](const char* name, auto policy, double max_dt, double max_dr) {
    policy.prepare(kd);
    const Recovery r = recover(policy, kd, source, kSensor, guess);
    REPORT(name, r);
    CHECK(r.result.usable());
    CHECK(r.dt < max_dt);
    CHECK(r.dr < drl::radians(max_dr));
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
  Scene s;
  s.points = cloud.points;
  s.normals = cloud.normals;
  const auto kd = makeMap(s, 0.3f);
  const drl::Pose3 sensor = drl::makePose3(2.6, -0.2, 0.8, 0.03, 0.05, 1.1);
  const auto source = sourceFrom(s, sensor, 1500, 0.0f, 21);
  const drl::Pose3 guess = sensor * kOffset;
  auto check = [&](const char* name, auto policy, double max_dt, double max_dr) {
    policy.prepare(kd);
    const Recovery r = recover(policy, kd, source, sensor, guess);
    REPORT(name, r);
    CHECK(r.result.usable());
    CHECK(r.dt < max_dt);
    CHECK(r.dr < drl::radians(max_dr));
  };
  check("pcl icp", drl::PclIcp(), 0.005, 0.2);
  check("pcl icp point-to-plane", drl::PclIcpPointToPlane(), 0.005, 0.2);
  check("pcl gicp", drl::PclGicp(), 0.005, 0.2);
  check("pcl ndt", drl::PclNdt(), 0.005, 0.2);
}
