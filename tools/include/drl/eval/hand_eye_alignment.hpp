#pragma once
// Trajectory alignment with a body offset: an external tracker follows a marker on the robot,
// not the robot base, so estimate_i ≈ A * gt_i * X, with A the tracker-to-map transform (what
// drl_evaluate --align fits, from positions only) and X the fixed marker-to-base transform
// (a hand-eye calibration). A rigid alignment alone cannot absorb X: with a lever arm L between
// marker and base, a rotation change of theta moves the marker by up to L * theta relative to
// the base (a marker 1 m above the base of a robot pitching 15 degrees on a pallet moves 0.26 m
// back). Rotation errors without X measure the mounting angle, not the tracking.
//
// A and X are fitted by alternation, each step a closed form that cannot increase the
// position residual sum_i |e_i - (A g_i X).t|^2:
//   - A: rigid SE(3) fit (Umeyama / Horn, no scale) of the marker-corrected positions
//     g_i.t + g_i.R x onto e_i;
//   - x (translation of X): linear least squares, R_A g_i.R x = e_i - R_A g_i.t - t_A;
//   - R_X: the rotation nearest (chordal L2 mean) to sum_i (R_A g_i.R)^T e_i.R.
// The lever arm is observable only through rotation changes, and only across their axes (a
// lever along the pitch axis does not move when the robot pitches): x is solved in the
// eigenbasis of its normal matrix and components whose eigenvalue (per pair) is below
// min_lever_eigenvalue are kept at zero. Scale is never fitted.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/eval/rigid_alignment.hpp"
#include "drl/eval/statistics.hpp"
#include "drl/registration/rigid_fit.hpp"

namespace drl::eval {

struct HandEyeAlignment {
  Pose3 world = Pose3::Identity();  ///< A: ground-truth frame -> map
  Pose3 body = Pose3::Identity();   ///< X: marker -> base
  int lever_axes = 0;               ///< directions of the lever arm the rotations pinned down (0-3)
  std::vector<double> translation_errors;  ///< m, |e_i.t - (A g_i X).t|
  std::vector<double> rotation_errors;     ///< rad, angle of (A g_i X).R^T e_i.R
  ErrorStatistics translation, rotation;
};

/// Pairs (estimate_i, ground_truth_i), already associated in time. Per pair, an eigenvalue of
/// the lever arm's normal matrix is the variance (rad^2) of the rotation angle about the other
/// two axes: 2e-3 is about 2.6 degrees rms.
inline HandEyeAlignment alignHandEye(const std::vector<Pose3>& estimate,
                                     const std::vector<Pose3>& ground_truth, int iterations = 2000,
                                     double min_lever_eigenvalue = 2e-3) {
  if (estimate.size() != ground_truth.size()) throw Error("hand-eye alignment: sizes differ");
  if (estimate.size() < 3) throw Error("hand-eye alignment: needs at least 3 pairs");
  const std::size_t n = estimate.size();
  HandEyeAlignment out;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  Pose3 A = Pose3::Identity();
  std::vector<Eigen::Vector3d> src(n), dst(n);
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t i = 0; i < n; ++i) {
      src[i] = ground_truth[i].linear() * x + ground_truth[i].translation();
      dst[i] = estimate[i].translation();
    }
    A = alignRigid3d(src, dst);
    // x = (sum M^T M)^-1 sum M^T b with M_i = R_A g_i.R orthonormal: the mean of M^T b, but the
    // general solve keeps the centring exact (t_A is refitted next iteration).
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    Eigen::Matrix3d mean_m = Eigen::Matrix3d::Zero();
    Eigen::Vector3d mean_c = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      mean_m += A.linear() * ground_truth[i].linear();
      mean_c += estimate[i].translation() - A.linear() * ground_truth[i].translation();
    }
    mean_m /= static_cast<double>(n);
    mean_c /= static_cast<double>(n);
    // Minimise over x with t_A eliminated (t_A = mean(c_i - M_i x)): centred M_i, c_i.
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Matrix3d M = A.linear() * ground_truth[i].linear() - mean_m;
      const Eigen::Vector3d c =
          estimate[i].translation() - A.linear() * ground_truth[i].translation() - mean_c;
      H += M.transpose() * M;
      b += M.transpose() * c;
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(H);
    Eigen::Vector3d x_new = Eigen::Vector3d::Zero();
    out.lever_axes = 0;
    for (int k = 0; k < 3; ++k) {
      if (es.eigenvalues()(k) > min_lever_eigenvalue * static_cast<double>(n)) {
        const Eigen::Vector3d v = es.eigenvectors().col(k);
        x_new += v * (v.dot(b) / es.eigenvalues()(k));
        ++out.lever_axes;
      }
    }
    const bool done = (x_new - x).norm() < 1e-9;
    x = x_new;
    if (done) break;
  }
  // Rotation of X: nearest rotation to sum (R_A g.R)^T e.R.
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    S += (A.linear() * ground_truth[i].linear()).transpose() * estimate[i].linear();
  }
  // The rotation R maximising tr(R^T S) = tr(R S^T): the Kabsch rotation of S^T.
  out.world = A;
  out.body = Pose3::Identity();
  out.body.linear() = kabschRotation(S.transpose());
  out.body.translation() = x;
  for (std::size_t i = 0; i < n; ++i) {
    const Pose3 g = A * ground_truth[i] * out.body;
    out.translation_errors.push_back((estimate[i].translation() - g.translation()).norm());
    out.rotation_errors.push_back(rotationAngle(g.linear().transpose() * estimate[i].linear()));
  }
  out.translation = statistics(out.translation_errors);
  out.rotation = statistics(out.rotation_errors);
  return out;
}

}  // namespace drl::eval
