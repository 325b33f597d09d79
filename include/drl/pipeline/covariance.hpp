#pragma once
// The covariance of an accepted pose: rmse^2 * information^-1 (the Gauss-Newton approximation),
// scaled by the pipeline's measured inflation factor (docs/reliability.md, "Covariance").
//
// What it is the covariance of (the layout of ROS's geometry_msgs/PoseWithCovariance): the pose
// of the robot base in the map frame, as (x, y, z, roll, pitch, yaw): the position in map axes
// (metres), the orientation as a small rotation about the map's fixed x, y, z axes (radians).
// Planar poses fill x, y and yaw; the other rows and columns are 0.
//
// Why a conversion: every registration linearises its residuals for a left perturbation
// T' = Exp(dt, dtheta) * T, rotating about the map origin, so its information is about
// (dt, dtheta). The base, at t, then moves by dt + dtheta x t: far from the origin (a building's
// or UTM coordinates) dt and dtheta are strongly correlated, and dt's own variance says little
// about the position's. With A = [[I, -[t]x], [0, I]], Cov(pose) = A Cov(dt, dtheta) A^T.

#include <Eigen/Core>
#include <Eigen/LU>

#include "drl/registration/registration_result.hpp"

namespace drl {

namespace detail {

/// Cov(dt, dtheta) of a left perturbation about the map origin -> Cov(position, orientation)
/// of a pose at `position`.
inline Eigen::Matrix<double, 6, 6> aboutPosition(const Eigen::Matrix<double, 6, 6>& about_origin,
                                                 const Eigen::Vector3d& position) {
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Identity();
  // -[t]x: the position moves by dtheta x t = -[t]x dtheta.
  A(0, 4) = position.z();
  A(0, 5) = -position.y();
  A(1, 3) = -position.z();
  A(1, 5) = position.x();
  A(2, 3) = position.y();
  A(2, 4) = -position.x();
  return A * about_origin * A.transpose();
}

}  // namespace detail

/// `inflation` multiplies the whole matrix: ICP's residuals are not independent (the map's
/// raster, the same wall seen by many beams), so rmse^2 * information^-1 is overconfident by a
/// factor measured against ground truth.
template <int Dimension>
Eigen::Matrix<double, 6, 6> poseCovariance(const RegistrationResult& r, double inflation = 1.0) {
  static_assert(Dimension == 2 || Dimension == 3, "drl: poses are planar (2) or spatial (3)");
  const double s2 = inflation * r.rmse * r.rmse;
  Eigen::Matrix<double, 6, 6> about_origin = Eigen::Matrix<double, 6, 6>::Zero();
  if constexpr (Dimension == 3) {
    const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu6(r.information);
    if (!lu6.isInvertible()) return about_origin;
    about_origin = s2 * lu6.inverse();
  } else {
    const Eigen::Matrix3d info = r.information.template topLeftCorner<3, 3>();
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(info);
    if (!lu.isInvertible()) return about_origin;
    const Eigen::Matrix3d cov = s2 * lu.inverse();
    const int idx[3] = {0, 1, 5};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) about_origin(idx[a], idx[b]) = cov(a, b);
  }
  return detail::aboutPosition(about_origin, r.pose.translation());
}

}  // namespace drl
