#pragma once
// Least-squares rigid alignment of two associated point sets, used to compare a trajectory with
// a ground truth recorded in an unknown frame (motion-capture or tracker frame).
//
// 3D: closed form of Umeyama (IEEE TPAMI 13(4), 1991) without the scale term, which is Horn's
// absolute orientation (JOSA A 4(4), 1987) solved by SVD, with the reflection guard (the one
// rigid fit of drl/registration/rigid_fit.hpp). Scale is
// not estimated: a localizer works in metric units, so a scale fit would only hide errors.
// Planar: the SE(2) special case (rotation about z + xy translation), whose optimal angle is
// atan2 of the summed cross and dot products of the centred points.

#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/registration/rigid_fit.hpp"

namespace drl::eval {

namespace detail {
inline void checkAlignmentInput(std::size_t src, std::size_t dst, std::size_t minimum) {
  if (src != dst) throw Error("rigid alignment: point sets differ in size");
  if (src < minimum) {
    throw Error("rigid alignment needs at least " + std::to_string(minimum) +
                " associated positions, got " + std::to_string(src));
  }
}

/// The centroids of the first Dim coordinates of src and of dst (equal sizes, not empty).
template <int Dim>
std::pair<Eigen::Matrix<double, Dim, 1>, Eigen::Matrix<double, Dim, 1>> centroids(
    const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst) {
  using Vector = Eigen::Matrix<double, Dim, 1>;
  Vector mu_s = Vector::Zero();
  Vector mu_d = Vector::Zero();
  for (std::size_t i = 0; i < src.size(); ++i) {
    mu_s += src[i].head<Dim>();
    mu_d += dst[i].head<Dim>();
  }
  const double n = static_cast<double>(src.size());
  return {mu_s / n, mu_d / n};
}

/// `spread` is the sum of the squared distances of the n source positions from their centroid.
inline void checkPositionsMove(double spread, double n) {
  if (spread < 1e-12 * n) {
    throw Error("rigid alignment: the positions do not move, the rotation is undetermined");
  }
}
}  // namespace detail

/// Rigid transform T minimising sum_i |dst_i - T * src_i|^2 over SE(3).
inline Pose3 alignRigid3d(const std::vector<Eigen::Vector3d>& src,
                          const std::vector<Eigen::Vector3d>& dst) {
  detail::checkAlignmentInput(src.size(), dst.size(), 3);
  const double n = static_cast<double>(src.size());
  const auto [mu_s, mu_d] = detail::centroids<3>(src, dst);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double spread = 0.0;
  for (std::size_t i = 0; i < src.size(); ++i) {
    cov += (src[i] - mu_s) * (dst[i] - mu_d).transpose();
    spread += (src[i] - mu_s).squaredNorm();
  }
  detail::checkPositionsMove(spread, n);
  // Umeyama's sign correction inside: without it a (near-)planar set can produce a reflection.
  return rigidFitFromCovariance(mu_s, mu_d, cov / n);
}

/// Planar rigid transform (rotation about z, xy translation, z untouched) minimising
/// sum_i |dst_i.xy - T * src_i.xy|^2.
inline Pose3 alignRigidPlanar(const std::vector<Eigen::Vector3d>& src,
                              const std::vector<Eigen::Vector3d>& dst) {
  detail::checkAlignmentInput(src.size(), dst.size(), 2);
  const double n = static_cast<double>(src.size());
  const auto [mu_s, mu_d] = detail::centroids<2>(src, dst);
  double dot = 0.0;
  double cross = 0.0;
  double spread = 0.0;
  for (std::size_t i = 0; i < src.size(); ++i) {
    const Eigen::Vector2d a = src[i].head<2>() - mu_s;
    const Eigen::Vector2d b = dst[i].head<2>() - mu_d;
    dot += a.dot(b);
    cross += a.x() * b.y() - a.y() * b.x();
    spread += a.squaredNorm();
  }
  detail::checkPositionsMove(spread, n);
  const double yaw = std::atan2(cross, dot);
  const Eigen::Rotation2Dd r(yaw);
  const Eigen::Vector2d t = mu_d - r.toRotationMatrix() * mu_s;
  return makePose3(t.x(), t.y(), 0.0, 0.0, 0.0, yaw);
}

}  // namespace drl::eval
