#pragma once
// The covariance of an accepted pose: rmse^2 * information^-1 (Gauss-Newton approximation).
// Planar (x, y, yaw) is placed in the (x, y, z, roll, pitch, yaw) layout; 6 DoF is used as
// it is.

#include <Eigen/Core>
#include <Eigen/LU>

#include "drl/registration/registration_result.hpp"

namespace drl {

template <int Dimension>
Eigen::Matrix<double, 6, 6> poseCovariance(const RegistrationResult& r) {
  static_assert(Dimension == 2 || Dimension == 3, "drl: poses are planar (2) or spatial (3)");
  const double s2 = r.rmse * r.rmse;
  if constexpr (Dimension == 3) {
    const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu6(r.information);
    return lu6.isInvertible() ? Eigen::Matrix<double, 6, 6>(s2 * lu6.inverse())
                              : Eigen::Matrix<double, 6, 6>::Zero();
  } else {
    const Eigen::Matrix3d info = r.information.template topLeftCorner<3, 3>();
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(info);
    const Eigen::Matrix3d cov =
        lu.isInvertible() ? Eigen::Matrix3d(s2 * lu.inverse()) : Eigen::Matrix3d::Zero();
    const int idx[3] = {0, 1, 5};
    Eigen::Matrix<double, 6, 6> out = Eigen::Matrix<double, 6, 6>::Zero();
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) out(idx[a], idx[b]) = cov(a, b);
    return out;
  }
}

}  // namespace drl
