#pragma once
// Point-to-plane information and the degeneracy test of the 6 DoF registrations. Degeneracy
// (a single plane, two planes, a corridor) is judged on the point-to-plane information
// J^T W J, J = [n^T, (p x n)^T]: expressed about the centroid of the matched points with
// rotations scaled by their rms radius so translation and rotation compare in metres, its
// smallest / largest eigenvalue ratio below min_information_ratio means some motion is not
// observed (Gelfand et al., "Geometrically stable sampling for the ICP algorithm", 3DIM 2003,
// section 3).

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "drl/registration/se3_increment.hpp"

namespace drl::detail {

/// Point-to-plane information J^T W J (J = [n^T, (p x n)^T]) plus what the degeneracy test
/// needs: the weighted centroid and spread of the matched points.
///
/// A class template (used as PlaneInformation, in double) so that its eigen-decomposition is
/// compiled only in the translation units that run a 6 DoF registration: as a plain class, every
/// file including a registration header paid for SelfAdjointEigenSolver<6x6> (about 6 s).
template <class Scalar>
struct BasicPlaneInformation {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Vector6 = Eigen::Matrix<Scalar, 6, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Matrix6 = Eigen::Matrix<Scalar, 6, 6>;

  Matrix6 H = Matrix6::Zero();
  Vector3 sum_p = Vector3::Zero();
  Scalar sum_sq = 0;
  Scalar weight = 0;

  void add(const Vector3& p, const Vector3& n, Scalar w) {
    Vector6 J;
    J << n, p.cross(n);
    // The upper triangle of H += w J J^T, written out: it runs once per correspondence and
    // iteration, and Eigen's rankUpdate is an out-of-line call of about 220 instructions for
    // these 21 products (callgrind, the 6 DoF arena run).
    const Vector6 wJ = w * J;
    for (int c = 0; c < 6; ++c)
      for (int r = 0; r <= c; ++r) H(r, c) += wJ(r) * J(c);
    sum_p += w * p;
    sum_sq += w * p.squaredNorm();
    weight += w;
  }

  Matrix6 information() const { return H.template selfadjointView<Eigen::Upper>(); }

  /// The information about the centroid c (dt = dt_c + [c]x dtheta) with rotations scaled by
  /// the rms radius L, so every coordinate is a displacement in metres; then the eigenvalue
  /// ratio is unit-free and independent of where the map origin is.
  bool degenerate(double min_ratio) const {
    if (!(weight > 0)) return true;
    const Vector3 c = sum_p / weight;
    const Scalar L2 = sum_sq / weight - c.squaredNorm();
    if (!(L2 > Scalar(1e-12))) return true;
    Matrix6 A = Matrix6::Identity();
    A.template topRightCorner<3, 3>() = skew(c);
    A.template bottomRightCorner<3, 3>() /= std::sqrt(L2);
    const Matrix6 Hn = A.transpose() * information() * A;
    Eigen::SelfAdjointEigenSolver<Matrix6> es(Hn, Eigen::EigenvaluesOnly);
    const Vector6 ev = es.eigenvalues();
    return !(ev(0) > min_ratio * ev(5)) || !(ev(5) > 0);
  }
};

using PlaneInformation = BasicPlaneInformation<double>;

}  // namespace drl::detail
