#pragma once
// The one weighted rigid fit (Kabsch / orthogonal Procrustes): the rotation R and translation t
// minimising sum_i w_i |R p_i + t - q_i|^2. With the weighted means mp, mq and the weighted
// cross-covariance C = sum_i w_i (p_i - mp)(q_i - mq)^T / sum_i w_i, R maximises tr(R C); for
// C = U S V^T it is R = V diag(1, 1, d) U^T with d = det(V U^T) guarding against a reflection
// (Umeyama, IEEE TPAMI 13(4), 1991, eq. 39-43 without the scale; Horn, JOSA A 4(4), 1987), and
// t = mq - R mp. Used by Icp3's point-to-point step, the feature RANSAC's minimal samples and
// the trajectory alignment of the evaluation tools.

#include <Eigen/Core>
#include <Eigen/SVD>
#include <cstddef>

#include "drl/core/pose.hpp"

namespace drl {

/// Rotation maximising tr(R C) (Umeyama 1991, eq. 39-40 with the reflection guard). Templates
/// over Eigen's matrix types (like the fits below) so that the SVD is compiled only where a fit
/// runs, not in every file that includes a registration header.
template <class Covariance>
Eigen::Matrix3d kabschRotation(const Eigen::MatrixBase<Covariance>& C) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d d(1.0, 1.0, (svd.matrixV() * svd.matrixU().transpose()).determinant());
  return svd.matrixV() * d.asDiagonal() * svd.matrixU().transpose();
}

/// q = T p fit from the weighted means and the cross-covariance C defined above.
template <class MeanP, class MeanQ, class Covariance>
Pose3 rigidFitFromCovariance(const Eigen::MatrixBase<MeanP>& mean_p,
                             const Eigen::MatrixBase<MeanQ>& mean_q,
                             const Eigen::MatrixBase<Covariance>& C) {
  Pose3 T = Pose3::Identity();
  T.linear() = kabschRotation(C);
  T.translation() = mean_q - T.linear() * mean_p;
  return T;
}

/// q_i = T p_i fit over n associated points (unit weights): means first, then the centred
/// cross-covariance, so points far from the origin lose no precision. `P` and `Q` are indexable
/// by i and return 3-vectors (float or double). The rotation is undetermined (returned
/// arbitrary) when the points are collinear: callers test for that.
template <class P, class Q>
Pose3 rigidFit(const P& p, const Q& q, std::size_t n) {
  Eigen::Vector3d mp = Eigen::Vector3d::Zero(), mq = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mp += p[i].template cast<double>();
    mq += q[i].template cast<double>();
  }
  mp /= static_cast<double>(n);
  mq /= static_cast<double>(n);
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    C.noalias() +=
        (p[i].template cast<double>() - mp) * (q[i].template cast<double>() - mq).transpose();
  }
  return rigidFitFromCovariance(mp, mq, C / static_cast<double>(n));
}

}  // namespace drl
