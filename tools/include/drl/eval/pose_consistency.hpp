#pragma once
// Is the reported covariance the size of the actual error? The normalised estimation error
// squared, NEES = e^T P^-1 e (Bar-Shalom, Li, Kirubarajan, "Estimation with Applications to
// Tracking and Navigation", 2001, section 5.4.2): e is the error of the estimate against the
// ground truth in the covariance's own coordinates (drl/pipeline/covariance.hpp: position in
// map axes, orientation as a rotation about the map's axes). For a consistent estimator the
// mean NEES over N estimates of dimension d lies, with 95 % probability, between
// chi2(0.025, N d) / N and chi2(0.975, N d) / N; mean / d above that is the covariance's
// overconfidence (the inflation factor that would make it consistent).

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <optional>

#include "drl/core/pose.hpp"

namespace drl::eval {

/// The error of `estimate` against `truth` as (position, rotation vector) in map axes:
/// truth = Exp(e) * estimate, the left perturbation the covariance describes.
inline Eigen::Matrix<double, 6, 1> leftError(const Pose3& estimate, const Pose3& truth) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = truth.translation() - estimate.translation();
  const Eigen::AngleAxisd rotation(truth.linear() * estimate.linear().transpose());
  e.tail<3>() = rotation.angle() * rotation.axis();
  return e;
}

/// NEES of one estimate over the axes in `axes` (x y yaw = {0, 1, 5} for planar poses, all six
/// for 6 DoF); nullopt when the covariance of those axes is not positive definite.
template <std::size_t N>
std::optional<double> nees(const Pose3& estimate, const Eigen::Matrix<double, 6, 6>& covariance,
                           const Pose3& truth, const int (&axes)[N]) {
  constexpr int n = static_cast<int>(N);
  const Eigen::Matrix<double, 6, 1> full = leftError(estimate, truth);
  Eigen::Matrix<double, n, 1> e;
  Eigen::Matrix<double, n, n> P;
  for (int a = 0; a < n; ++a) {
    e(a) = full(axes[a]);
    for (int b = 0; b < n; ++b) P(a, b) = covariance(axes[a], axes[b]);
  }
  const Eigen::LLT<Eigen::Matrix<double, n, n>> llt(P);
  if (llt.info() != Eigen::Success) return std::nullopt;
  return e.dot(llt.solve(e));
}

/// Quantile of the chi-square distribution with k degrees of freedom (Wilson and Hilferty's
/// cube-root approximation: within 0.1 % of the exact value for k >= 30, which the mean over a
/// run always has). z: the standard normal quantile (-1.959964 and 1.959964 for 95 %).
inline double chiSquareQuantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}

/// Mean NEES over a run and its two-sided 95 % consistency interval.
struct NeesSummary {
  std::size_t count = 0;
  double sum = 0.0;
  int dimension = 0;

  void add(double value) {
    ++count;
    sum += value;
  }
  double mean() const { return count ? sum / static_cast<double>(count) : 0.0; }
  double lowerBound() const {
    return chiSquareQuantile(static_cast<double>(count) * dimension, -1.959964) /
           static_cast<double>(count);
  }
  double upperBound() const {
    return chiSquareQuantile(static_cast<double>(count) * dimension, 1.959964) /
           static_cast<double>(count);
  }
  /// Mean NEES / dimension: the factor the covariance is too small by (1: consistent).
  double overconfidence() const { return mean() / dimension; }
};

}  // namespace drl::eval
