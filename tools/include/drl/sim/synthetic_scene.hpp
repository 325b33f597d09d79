#pragma once
// A built-in 3D scene for the depth-camera simulator, so tests and examples need no map file:
// a 4 x 5 m floor at z = 0 with boxes on it, sampled on a regular grid with outward normals.
// It plays the part of the ASL arena map (a patch of floor and objects, no walls) and has the
// same kind of content: large planes plus a few objects that occlude each other.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "drl/core/point_cloud.hpp"

namespace drl::sim {

struct SceneBox {
  Eigen::Vector3f min, max;
};

/// Adds the grid-sampled rectangle p0 + a u + b v (u in [0, |a|], v in [0, |b|]) with normal n.
inline void addRectangle(PointCloud& cloud, const Eigen::Vector3f& p0, const Eigen::Vector3f& a,
                         const Eigen::Vector3f& b, const Eigen::Vector3f& n, float spacing) {
  const int na = std::max(1, static_cast<int>(std::round(a.norm() / spacing)));
  const int nb = std::max(1, static_cast<int>(std::round(b.norm() / spacing)));
  for (int i = 0; i <= na; ++i) {
    for (int j = 0; j <= nb; ++j) {
      cloud.points.push_back(p0 + a * (static_cast<float>(i) / static_cast<float>(na)) +
                             b * (static_cast<float>(j) / static_cast<float>(nb)));
      cloud.normals.push_back(n);
    }
  }
}

/// The five visible faces of a box standing on the floor (its bottom is hidden).
inline void addBox(PointCloud& cloud, const SceneBox& box, float spacing) {
  const Eigen::Vector3f d = box.max - box.min;
  const Eigen::Vector3f x(d.x(), 0, 0), y(0, d.y(), 0), z(0, 0, d.z());
  const Eigen::Vector3f& lo = box.min;
  addRectangle(cloud, lo + z, x, y, Eigen::Vector3f::UnitZ(), spacing);
  addRectangle(cloud, lo, x, z, -Eigen::Vector3f::UnitY(), spacing);
  addRectangle(cloud, lo + y, x, z, Eigen::Vector3f::UnitY(), spacing);
  addRectangle(cloud, lo, y, z, -Eigen::Vector3f::UnitX(), spacing);
  addRectangle(cloud, lo + x, y, z, Eigen::Vector3f::UnitX(), spacing);
}

inline std::vector<SceneBox> syntheticSceneBoxes() {
  return {{{0.6f, 0.8f, 0.0f}, {1.2f, 1.4f, 0.5f}},
          {{2.4f, 1.5f, 0.0f}, {2.9f, 2.2f, 1.0f}},
          {{1.5f, 3.2f, 0.0f}, {2.5f, 3.6f, 0.3f}},
          {{3.0f, 3.8f, 0.0f}, {3.4f, 4.2f, 1.4f}}};
}

/// Floor [0, 4] x [0, 5] at z = 0 plus syntheticSceneBoxes(), sampled every `spacing` m.
inline PointCloud makeSyntheticScene(float spacing = 0.02f) {
  PointCloud cloud;
  addRectangle(cloud, Eigen::Vector3f::Zero(), Eigen::Vector3f(4.0f, 0, 0),
               Eigen::Vector3f(0, 5.0f, 0), Eigen::Vector3f::UnitZ(), spacing);
  for (const SceneBox& b : syntheticSceneBoxes()) addBox(cloud, b, spacing);
  return cloud;
}

}  // namespace drl::sim
