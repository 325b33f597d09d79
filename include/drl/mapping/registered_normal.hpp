#pragma once
// The normal of a point a map updater adds to a map with normals: PCA over the registered
// points of the same update within a radius, facing the sensor (a map point's normal points to
// the side it was seen from, as the map's own normals do). Shared by the point integration and
// the occupancy voxel updater.

#include <Eigen/Core>
#include <cstddef>

#include "drl/filters/pca_normal.hpp"
#include "drl/mapping/map_updater.hpp"

namespace drl {

/// Zero when fewer than Dim registered points lie within `radius` of p (most likely noise).
/// A linear scan: the points that get a normal are the few that landed in new voxels, the
/// registered cloud is a preprocessed scan.
template <int Dim>
Eigen::Matrix<float, Dim, 1> registeredPointNormal(const MapUpdate<Eigen::Matrix<float, Dim, 1>>& u,
                                                   const Eigen::Matrix<float, Dim, 1>& p,
                                                   float radius) {
  const float r2 = radius * radius;
  PcaAccumulator<Dim> acc;
  for (const auto& q : u.cloud)
    if ((q - p).squaredNorm() <= r2) acc.add((q - p).template cast<double>());
  if (acc.count() < static_cast<std::size_t>(Dim)) return Eigen::Matrix<float, Dim, 1>::Zero();
  Eigen::Matrix<double, Dim, 1> n = pcaNormal<Dim>(acc.covariance()).normal;
  const Eigen::Matrix<double, Dim, 1> to_sensor =
      u.sensor_origin.template head<Dim>() - p.template cast<double>();
  if (n.dot(to_sensor) < 0.0) n = -n;
  return n.template cast<float>();
}

}  // namespace drl
