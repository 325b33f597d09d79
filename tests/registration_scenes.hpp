#pragma once
// Synthetic 3D scenes with exact ground truth and the recovery check shared by the 3D
// registration tests (test_registration_3d.cpp: drl's policies, test_pcl_registration_3d.cpp:
// the PCL-backed ones): a stratified-random room corner, a single plane, a loaded map cloud,
// maps over them and sensor clouds sampled from them.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <drl/core/point_cloud.hpp>
#include <drl/core/pose.hpp>
#include <drl/registration/registration_result.hpp>
#include <drl/search/kdtree.hpp>
#include <drl/search/spatial_map.hpp>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

namespace registration_scenes {

using Vec3 = Eigen::Vector3f;

struct Scene {
  std::vector<Vec3> points, normals;
  std::mt19937 rng{1234};
};

/// Samples the rectangle o + a u + b v (a, b in [0, 1]) with normal n: one random point per
/// h x h cell (stratified). An exactly regular lattice is avoided on purpose: against a
/// lattice, point-to-point ICP from a subset of its own points has lattice-aligned fixed points
/// (about 1 cm / 0.5 degrees for the offset used here), which scanned maps do not have.
inline void addRect(Scene& s, const Vec3& o, const Vec3& u, const Vec3& v, const Vec3& n, float h) {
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
inline void addBox(Scene& s, float cx, float cy, float a, float b, float hz, float yaw, float h) {
  const Vec3 ex(std::cos(yaw), std::sin(yaw), 0.0f), ey(-std::sin(yaw), std::cos(yaw), 0.0f);
  const Vec3 ez = Vec3::UnitZ(), c(cx, cy, 0.0f);
  addRect(s, c + a * ex - b * ey, 2 * b * ey, hz * ez, ex, h);
  addRect(s, c - a * ex - b * ey, 2 * b * ey, hz * ez, -ex, h);
  addRect(s, c - a * ex + b * ey, 2 * a * ex, hz * ez, ey, h);
  addRect(s, c - a * ex - b * ey, 2 * a * ex, hz * ez, -ey, h);
  addRect(s, c - a * ex - b * ey + hz * ez, 2 * a * ex, 2 * b * ey, ez, h);
}

/// Fibonacci-sampled sphere (outward normals).
inline void addSphere(Scene& s, const Vec3& c, float r, float h) {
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
inline Scene roomCorner(float h = 0.025f) {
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

inline Scene singlePlane(float h = 0.025f) {
  Scene s;
  addRect(s, Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0, 3, 0), Vec3::UnitZ(), h);
  return s;
}

/// A loaded map cloud (with normals) as a scene, to sample sources from and build maps over.
inline Scene sceneOf(const drl::PointCloud& cloud) {
  Scene s;
  s.points = cloud.points;
  s.normals = cloud.normals;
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
inline std::vector<Vec3> sourceFrom(const Scene& s, const drl::Pose3& sensor, std::size_t n,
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

inline double translationError(const drl::Pose3& a, const drl::Pose3& b) {
  return (a.translation() - b.translation()).norm();
}
inline double rotationError(const drl::Pose3& a, const drl::Pose3& b) {
  return drl::rotationAngle(a.linear().transpose() * b.linear());
}

inline const drl::Pose3 kSensor = drl::makePose3(1.3, 1.4, 0.9, 0.05, -0.04, 0.7);
// 0.1 m and ~5.4 degrees over mixed axes, z/roll/pitch included.
inline const drl::Pose3 kOffset =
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

/// The check of a recovered offset: a usable result within max_dt (m) and max_dr_deg (degrees)
/// of the truth, reported under `name`.
inline void checkRecovered(const char* name, const Recovery& r, double max_dt, double max_dr_deg) {
  REPORT(name, r);
  CHECK(r.result.usable());
  CHECK(r.dt < max_dt);
  CHECK(r.dr < drl::radians(max_dr_deg));
}

}  // namespace registration_scenes
