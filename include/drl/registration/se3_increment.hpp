#pragma once
// SE(3) pieces shared by the 6 DoF registrations (Icp3, Gicp, Ndt3): 6-vectors and matrices over
// (dt, dtheta), the cross-product matrix and the left-perturbation update T <- Exp(delta) T
// (Barfoot, "State Estimation for Robotics", 2017, section 7.1.6: perturbations on the left).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "drl/core/pose.hpp"

namespace drl::detail {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

/// T <- Exp(delta) T for the left perturbation delta = (dt, dtheta): the rotation vector is
/// applied exactly, the translation to first order (the convergence point is the same).
inline Pose3 applyLeftIncrement(const Pose3& T, const Vector6d& delta) {
  const Eigen::Vector3d dtheta = delta.tail<3>();
  const double angle = dtheta.norm();
  Pose3 D = Pose3::Identity();
  if (angle > 0.0) D.linear() = Eigen::AngleAxisd(angle, dtheta / angle).toRotationMatrix();
  D.translation() = delta.head<3>();
  return orthonormalized(D * T);
}

}  // namespace drl::detail
