#pragma once
// How well a cloud fits the map at a given pose, reported like drl's own registrations: used to
// fill the results of registrations that do not report these themselves (the PCL adapters).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drl/core/pose.hpp"
#include "drl/registration/correspondences.hpp"
#include "drl/registration/plane_information.hpp"
#include "drl/search/spatial_map.hpp"

namespace drl::detail {

/// How well `source` at `pose` fits the map: correspondences within max_distance, rmse and
/// information (point-to-plane when the map has normals, else point-to-point), degeneracy
/// (only judged with normals).
struct FitEvaluation {
  std::uint32_t correspondences = 0;
  double rmse = 0.0;
  Matrix6d information = Matrix6d::Zero();
  bool degenerate = false;
};

template <class Search>
FitEvaluation evaluateFit(const SpatialMap<Search>& map, const std::vector<Eigen::Vector3f>& source,
                          const Pose3& pose, float max_distance, double min_information_ratio) {
  FitEvaluation out;
  const Eigen::Matrix3f R = pose.linear().cast<float>();
  const Eigen::Vector3f t = pose.translation().cast<float>();
  const float max_d2 = max_distance * max_distance;
  const bool normals = map.hasNormals();
  PlaneInformation plane;
  Matrix6d H = Matrix6d::Zero();
  double sq = 0.0;
  auto accumulate = [&](std::size_t j, const Eigen::Vector3f& p, float squared_distance) {
    const Eigen::Vector3d pd = p.cast<double>();
    ++out.correspondences;
    if (normals) {
      const Eigen::Vector3d n = map.normals[j].template cast<double>();
      const double r = n.dot(pd - map.points[j].template cast<double>());
      sq += r * r;
      plane.add(pd, n, 1.0);
    } else {
      sq += squared_distance;
      Eigen::Matrix<double, 3, 6> J;
      J << Eigen::Matrix3d::Identity(), -skew(pd);
      H.noalias() += J.transpose() * J;
    }
  };
  forEachCorrespondence(map, source, R, t, max_d2, accumulate);
  if (out.correspondences == 0) return out;
  out.rmse = std::sqrt(sq / out.correspondences);
  if (normals) {
    out.information = plane.information();
    out.degenerate = plane.degenerate(min_information_ratio);
  } else {
    out.information = H;
  }
  return out;
}

}  // namespace drl::detail
