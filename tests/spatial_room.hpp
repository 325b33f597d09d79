#pragma once
// A closed 4 x 3 x 2.5 m room (floor, ceiling, four walls) with a box, so that no motion is
// unobserved: the 6 DoF map of the tests that need no dataset (test_spatial_pipeline,
// test_steady_state).

#include <Eigen/Core>
#include <drl/core/point_cloud.hpp>
#include <random>

namespace drl::test {

/// Points on a 2 cm grid, each moved along its surface by up to `jitter` (seeded, repeatable),
/// with normals pointing inwards.
inline PointCloud closedRoomCloud(float jitter) {
  PointCloud c;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> j(-jitter, jitter);
  auto rect = [&](Eigen::Vector3f o, Eigen::Vector3f u, Eigen::Vector3f v, Eigen::Vector3f n) {
    const int nu = static_cast<int>(u.norm() / 0.02f), nv = static_cast<int>(v.norm() / 0.02f);
    for (int a = 0; a <= nu; ++a)
      for (int b = 0; b <= nv; ++b) {
        const Eigen::Vector3f p =
            o + u * (static_cast<float>(a) / nu) + v * (static_cast<float>(b) / nv);
        c.points.push_back(jitter > 0.0f ? p + (u.normalized() * j(rng)) + (v.normalized() * j(rng))
                                         : p);
        c.normals.push_back(n);
      }
  };
  const Eigen::Vector3f X = Eigen::Vector3f::UnitX(), Y = Eigen::Vector3f::UnitY(),
                        Z = Eigen::Vector3f::UnitZ();
  rect({0, 0, 0}, 4 * X, 3 * Y, Z);
  rect({0, 0, 2.5f}, 4 * X, 3 * Y, -Z);
  rect({0, 0, 0}, 4 * X, 2.5f * Z, Y);
  rect({0, 3, 0}, 4 * X, 2.5f * Z, -Y);
  rect({0, 0, 0}, 3 * Y, 2.5f * Z, X);
  rect({4, 0, 0}, 3 * Y, 2.5f * Z, -X);
  rect({2.5f, 1, 0}, 0.5f * Y, 0.8f * Z, -X);  // a box face
  rect({2.5f, 1, 0.8f}, 0.5f * X, 0.5f * Y, Z);
  return c;
}

}  // namespace drl::test
