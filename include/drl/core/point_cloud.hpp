#pragma once
// drl's own cloud: structure of arrays, reused across scans (clear() keeps the capacity, so
// the steady state does not allocate). Optional per-point normals and intensities.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "drl/core/cloud_traits.hpp"

namespace drl {

struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;  // empty, or one per point
  std::vector<float> intensities;        // empty, or one per point

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool hasNormals() const { return !normals.empty() && normals.size() == points.size(); }
  bool hasIntensities() const {
    return !intensities.empty() && intensities.size() == points.size();
  }
  void clear() {
    points.clear();
    normals.clear();
    intensities.clear();
  }
  void reserve(std::size_t n) {
    points.reserve(n);
    normals.reserve(n);
    intensities.reserve(n);
  }
};

template <>
struct CloudTraits<PointCloud> {
  using Scalar = float;
  static std::size_t size(const PointCloud& c) { return c.points.size(); }
  static Eigen::Vector3f point(const PointCloud& c, std::size_t i) { return c.points[i]; }
  static bool hasNormals(const PointCloud& c) { return c.hasNormals(); }
  static Eigen::Vector3f normal(const PointCloud& c, std::size_t i) { return c.normals[i]; }
  static bool hasIntensity(const PointCloud& c) { return c.hasIntensities(); }
  static float intensity(const PointCloud& c, std::size_t i) { return c.intensities[i]; }
};

/// Copies any cloud into a drl::PointCloud (used at the boundary, e.g. map loading).
template <Cloud C>
PointCloud toPointCloud(const C& in) {
  PointCloud out;
  const std::size_t n = cloudSize(in);
  out.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.points.push_back(cloudPoint(in, i));
  if constexpr (CloudWithNormals<C>) {
    if (CloudTraits<C>::hasNormals(in)) {
      out.normals.reserve(n);
      for (std::size_t i = 0; i < n; ++i) out.normals.push_back(CloudTraits<C>::normal(in, i));
    }
  }
  if constexpr (CloudWithIntensity<C>) {
    if (CloudTraits<C>::hasIntensity(in)) {
      out.intensities.reserve(n);
      for (std::size_t i = 0; i < n; ++i)
        out.intensities.push_back(CloudTraits<C>::intensity(in, i));
    }
  }
  return out;
}

}  // namespace drl
