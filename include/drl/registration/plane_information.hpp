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
struct PlaneInformation {
  Matrix6d H = Matrix6d::Zero();
  Eigen::Vector3d sum_p = Eigen::Vector3d::Zero();
  double sum_sq = 0.0;
  double weight = 0.0;

  void add(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double w) {
    Vector6d J;
    J << n, p.cross(n);
    H.selfadjointView<Eigen::Upper>().rankUpdate(J, w);
    sum_p += w * p;
    sum_sq += w * p.squaredNorm();
    weight += w;
  }

  Matrix6d information() const { return H.selfadjointView<Eigen::Upper>(); }

  /// The information about the centroid c (dt = dt_c + [c]x dtheta) with rotations scaled by
  /// the rms radius L, so every coordinate is a displacement in metres; then the eigenvalue
  /// ratio is unit-free and independent of where the map origin is.
  bool degenerate(double min_ratio) const {
    if (!(weight > 0.0)) return true;
    const Eigen::Vector3d c = sum_p / weight;
    const double L2 = sum_sq / weight - c.squaredNorm();
    if (!(L2 > 1e-12)) return true;
    Matrix6d A = Matrix6d::Identity();
    A.topRightCorner<3, 3>() = skew(c);
    A.bottomRightCorner<3, 3>() /= std::sqrt(L2);
    const Matrix6d Hn = A.transpose() * information() * A;
    Eigen::SelfAdjointEigenSolver<Matrix6d> es(Hn, Eigen::EigenvaluesOnly);
    const Vector6d ev = es.eigenvalues();
    return !(ev(0) > min_ratio * ev(5)) || !(ev(5) > 0.0);
  }
};

}  // namespace drl::detail
