#pragma once
// The one PCA normal routine (2D and 3D): the normal of a neighbourhood is the eigenvector of
// the smallest eigenvalue of its covariance, as in PCL's NormalEstimation and Hoppe et al.
// 1992 ("Surface reconstruction from unorganized points", section 3.2: the tangent plane of
// a point is the least-squares plane of its k nearest neighbours). Used by the 3D normal
// filter (points, k nearest or radius) and by the line normals of 2D grid maps (cells).
//
// Why offsets from a reference point, in double: a depth frame is metres from the origin, and
// sums of squares of absolute float coordinates would lose the millimetre structure; the
// covariance is translation invariant, so the caller subtracts a nearby point (the query
// itself) first.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cstddef>

namespace drl {

template <int Dim>
class PcaAccumulator {
 public:
  static_assert(Dim == 2 || Dim == 3, "PcaAccumulator: 2D or 3D neighbourhoods");
  using VecD = Eigen::Matrix<double, Dim, 1>;
  using MatD = Eigen::Matrix<double, Dim, Dim>;

  /// Adds one neighbour, as its offset from the reference point.
  void add(const VecD& d) {
    sum_ += d;
    sum_sq_ += d * d.transpose();
    ++n_;
  }
  std::size_t count() const { return n_; }

  /// Population covariance E[d d^T] - E[d] E[d]^T of the neighbours added (count() > 0).
  MatD covariance() const {
    const VecD mean = sum_ / static_cast<double>(n_);
    return sum_sq_ / static_cast<double>(n_) - mean * mean.transpose();
  }

 private:
  VecD sum_ = VecD::Zero();
  MatD sum_sq_ = MatD::Zero();
  std::size_t n_ = 0;
};

template <int Dim>
struct PcaNormal {
  Eigen::Matrix<double, Dim, 1> normal;       // unit, sign arbitrary
  Eigen::Matrix<double, Dim, 1> eigenvalues;  // ascending
};

/// Normal and eigenvalues of a covariance. 3x3: the closed form (Eigen's computeDirect, the
/// trigonometric roots of the characteristic cubic, Smith 1961), several times faster per
/// point than iterating, which matters for per-frame 3D normals. 2x2: Eigen's iterative
/// solver; grid-map normals are computed once per map, and on isotropic neighbourhoods (a
/// lone block of cells, where every direction is an eigenvector) it picks the eigenvector the
/// grid-map normals have always had, so maps keep bit-identical normals and the poses
/// matched against them.
template <int Dim>
PcaNormal<Dim> pcaNormal(const Eigen::Matrix<double, Dim, Dim>& covariance) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, Dim, Dim>> eig;
  if constexpr (Dim == 3) {
    eig.computeDirect(covariance);
  } else {
    eig.compute(covariance);
  }
  return {eig.eigenvectors().col(0), eig.eigenvalues()};
}

}  // namespace drl
