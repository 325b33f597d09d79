#pragma once
// A point map as surfels for the depth-camera simulator: every map point becomes a disc
// centred on it, oriented by its normal, with a radius from the local point spacing, so the
// rendered surfaces are continuous (a bare point map seen from 1 m would be mostly holes: at
// 2 cm spacing each point covers about one pixel in twelve).
//
// Radius: scale x the mean distance to the point's 4 nearest neighbours, clamped to
// [min_radius, max_radius]. On a regular grid of spacing s the 4 nearest are at s, and discs of
// radius >= s / sqrt(2) cover the plane; the default scale 1.0 overlaps them comfortably so
// irregular spacing (scanned maps) leaves no holes either. The clamp keeps isolated points
// from growing into large discs. Maps without normals get PCA normals (16 neighbours).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/filters/neighbour_grid.hpp"
#include "drl/filters/normal_estimation.hpp"

namespace drl::sim {

struct SurfelOptions {
  float radius_scale = 1.0f;
  std::size_t neighbours = 4;
  float min_radius = 0.002f;  // m
  float max_radius = 0.06f;   // m
};

struct SurfelMap {
  std::vector<Eigen::Vector3f> centers;
  std::vector<Eigen::Vector3f> normals;  // unit
  std::vector<float> radii;
  Eigen::Vector3f min = Eigen::Vector3f::Zero();  // bounding box of the centres
  Eigen::Vector3f max = Eigen::Vector3f::Zero();

  std::size_t size() const { return centers.size(); }
  bool empty() const { return centers.empty(); }
  Eigen::Vector3f center() const { return 0.5f * (min + max); }
  float medianRadius() const {
    if (radii.empty()) return 0.0f;
    std::vector<float> r = radii;
    std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
    return r[r.size() / 2];
  }

  /// Surfels from a cloud (normals estimated when it has none). Non-finite points and points
  /// whose normal cannot be estimated are dropped.
  static SurfelMap fromCloud(const PointCloud& cloud, const SurfelOptions& options = {}) {
    if (!(options.radius_scale > 0.0f) || !(options.min_radius > 0.0f) ||
        !(options.max_radius >= options.min_radius) || options.neighbours == 0) {
      throw Error("surfel map: radius scale and radii must be > 0, max >= min, neighbours >= 1");
    }
    std::vector<Eigen::Vector3f> points, normals;
    if (cloud.hasNormals()) {
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3f n = cloud.normals[i];
        if (!cloud.points[i].allFinite() || !n.allFinite() || !(n.norm() > 1e-6f)) continue;
        points.push_back(cloud.points[i]);
        normals.push_back(n.normalized());
      }
    } else {
      NormalEstimation estimation(16);
      estimation.filter(cloud.points, points);
      normals = estimation.normals();
    }
    if (points.empty()) throw Error("surfel map: the cloud has no valid point");
    SurfelMap map;
    map.centers = std::move(points);
    map.normals = std::move(normals);
    map.radii.resize(map.centers.size());
    NeighbourGrid grid;
    grid.suggestCellSize(map.centers, options.neighbours);  // builds the grid
    std::vector<NeighbourGrid::Neighbour> nb;
    for (std::size_t i = 0; i < map.centers.size(); ++i) {
      grid.knn(map.centers[i], options.neighbours, nb, static_cast<std::int64_t>(i));
      float mean = options.max_radius / options.radius_scale;
      if (!nb.empty()) {
        float s = 0.0f;
        for (const auto& n : nb) s += std::sqrt(n.first);
        mean = s / static_cast<float>(nb.size());
      }
      map.radii[i] =
          std::clamp(options.radius_scale * mean, options.min_radius, options.max_radius);
    }
    map.min = map.max = map.centers.front();
    for (const auto& c : map.centers) {
      map.min = map.min.cwiseMin(c);
      map.max = map.max.cwiseMax(c);
    }
    return map;
  }
};

}  // namespace drl::sim
