#pragma once
// 3D ICP on SE(3), 6 DoF (x, y, z, roll, pitch, yaw). Two objectives, chosen at compile time:
//  - PointToPoint: weighted closed-form SE(3) alignment of the correspondences each iteration
//    (Besl & McKay 1992 ICP; rotation from the SVD of the weighted cross-covariance, Umeyama
//    1991 / Horn 1987, with the reflection guard);
//  - PointToPlane: Gauss-Newton with a little Levenberg damping on the point-to-plane residual
//    n_q . (R p + t - q) (Chen & Medioni 1992), linearised with a left perturbation
//    T <- Exp(delta) T, delta = (dt, dtheta) in the map frame; needs map normals.
// Correspondences come from the map's search structure (kd-tree or voxel hash), bounded by a
// radius; a robust kernel re-weights residuals (IRLS). Convergence on iterations, translation and
// rotation epsilon, relative error change and a wall-time limit, as Icp2. Nothing allocates.
//
// Degeneracy (a single plane, two planes, a corridor) is judged on the point-to-plane
// information (from the map normals; for PointToPoint too when the map has normals, since the
// point-to-point information is regular for any three non-collinear points even on a plane):
// expressed about the centroid of the matched points with rotations scaled by their rms radius
// so translation and rotation compare in metres, its smallest / largest eigenvalue ratio below
// min_information_ratio means some motion is not observed (Gelfand et al., "Geometrically
// stable sampling for the ICP algorithm", 3DIM 2003).

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "drl/core/pose.hpp"
#include "drl/registration/objectives.hpp"
#include "drl/registration/registration_result.hpp"
#include "drl/registration/robust_kernel.hpp"
#include "drl/search/spatial_map.hpp"
#include "drl/registration/icp_3d_config.hpp"

namespace drl {

namespace detail {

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

/// Identifies the map a policy was prepared for, by its size and 8 evenly spaced points, so a
/// copy of the map (the same content) is accepted and a different map is caught in O(1).
class MapFingerprint {
 public:
  explicit MapFingerprint(const std::vector<Eigen::Vector3f>& points = {}) : size_(points.size()) {
    for (std::size_t k = 0; k < kSamples; ++k) {
      samples_[k] = points.empty() ? Eigen::Vector3f::Zero()
                                   : points[k * (points.size() - 1) / (kSamples - 1)];
    }
  }
  bool operator==(const MapFingerprint& o) const {
    if (size_ != o.size_) return false;
    for (std::size_t k = 0; k < kSamples; ++k) {
      if (samples_[k] != o.samples_[k]) return false;
    }
    return true;
  }

 private:
  static constexpr std::size_t kSamples = 8;
  std::size_t size_ = 0;
  Eigen::Vector3f samples_[kSamples];
};

/// How well `source` at `pose` fits the map: correspondences within max_distance, rmse and
/// information (point-to-plane when the map has normals, else point-to-point), degeneracy
/// (only judged with normals). Used to report PCL-backed results like drl's own.
struct FitEvaluation {
  std::uint32_t correspondences = 0;
  double rmse = 0.0;
  Matrix6d information = Matrix6d::Zero();
  bool degenerate = false;
};

template <class Search>
FitEvaluation evaluateFit(const SpatialMap<Search>& map, const std::vector<Eigen::Vector3f>& source,
                          const Pose3& pose, float max_distance, double min_information_ratio) {
  FitEvaluation out;
  const Eigen::Matrix3f R = pose.linear().cast<float>();
  const Eigen::Vector3f t = pose.translation().cast<float>();
  const float max_d2 = max_distance * max_distance;
  const bool normals = map.hasNormals();
  PlaneInformation plane;
  Matrix6d H = Matrix6d::Zero();
  double sq = 0.0;
  for (const Eigen::Vector3f& s : source) {
    if (!s.allFinite()) continue;
    const Eigen::Vector3f p = R * s + t;
    const Nearest nn = map.search.nearest(p);
    if (!nn.found() || nn.squared_distance > max_d2) continue;
    const auto j = static_cast<std::size_t>(nn.index);
    const Eigen::Vector3d pd = p.cast<double>();
    ++out.correspondences;
    if (normals) {
      const Eigen::Vector3d n = map.normals[j].template cast<double>();
      const double r = n.dot(pd - map.points[j].template cast<double>());
      sq += r * r;
      plane.add(pd, n, 1.0);
    } else {
      sq += nn.squared_distance;
      Eigen::Matrix<double, 3, 6> J;
      J << Eigen::Matrix3d::Identity(), -skew(pd);
      H.noalias() += J.transpose() * J;
    }
  }
  if (out.correspondences == 0) return out;
  out.rmse = std::sqrt(sq / out.correspondences);
  if (normals) {
    out.information = plane.information();
    out.degenerate = plane.degenerate(min_information_ratio);
  } else {
    out.information = H;
  }
  return out;
}

}  // namespace detail

template <class Objective = PointToPlane>
class Icp3 {
 public:
  static_assert(std::is_same_v<Objective, PointToPoint> || std::is_same_v<Objective, PointToPlane>,
                "Icp3 objectives: PointToPoint or PointToPlane");
  static constexpr bool kPointToPlane = std::is_same_v<Objective, PointToPlane>;
  static constexpr int kDof = 6;
  Icp3Config config;

  Icp3() = default;
  explicit Icp3(Icp3Config c) : config(c) {}

  /// Aligns `source` (points in the sensor frame) to the map starting from `guess` (sensor in
  /// map). Non-finite source points are skipped.
  template <class Search>
  RegistrationResult align(const SpatialMap<Search>& map,
                           const std::vector<Eigen::Vector3f>& source, const Pose3& guess) const;
};

// ---------------------------------------------------------------------------------------------

template <class Objective>
template <class Search>
RegistrationResult Icp3<Objective>::align(const SpatialMap<Search>& map,
                                          const std::vector<Eigen::Vector3f>& source,
                                          const Pose3& guess) const {
  using Clock = std::chrono::steady_clock;
  using detail::Matrix6d;
  using detail::Vector6d;
  const auto start = Clock::now();
  RegistrationResult result;
  result.pose = isFinite(guess) ? guess : Pose3::Identity();             // never a non-finite pose
  if (source.empty() || map.empty() || !isFinite(guess)) return result;  // InvalidInput
  const bool normals = map.hasNormals();
  if constexpr (kPointToPlane) {
    if (!normals) return result;
  }

  Pose3 T = orthonormalized(guess);
  const float max_d2 = config.max_correspondence_distance * config.max_correspondence_distance;
  double previous_mse = -1.0;
  Matrix6d last_information = Matrix6d::Zero();
  detail::PlaneInformation last_plane;

  for (int it = 0; it < config.max_iterations; ++it) {
    result.iterations = it + 1;
    const Eigen::Matrix3f R = T.linear().cast<float>();
    const Eigen::Vector3f t = T.translation().cast<float>();

    detail::PlaneInformation plane;  // the point-to-plane system (and degeneracy test)
    Vector6d g = Vector6d::Zero();
    // Point-to-point accumulators: weighted sums of p, q, p q^T and p p^T.
    double wsum = 0.0;
    Eigen::Vector3d sum_p = Eigen::Vector3d::Zero(), sum_q = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sum_pq = Eigen::Matrix3d::Zero(), sum_pp = Eigen::Matrix3d::Zero();
    double sq_error = 0.0;
    std::uint32_t matched = 0;

    for (const Eigen::Vector3f& s : source) {
      if (!s.allFinite()) continue;
      const Eigen::Vector3f p = R * s + t;
      const Nearest nn = map.search.nearest(p);
      if (!nn.found() || nn.squared_distance > max_d2) continue;
      const auto j = static_cast<std::size_t>(nn.index);
      const Eigen::Vector3d pd = p.cast<double>();
      const Eigen::Vector3d qd = map.points[j].template cast<double>();
      if constexpr (kPointToPlane) {
        const Eigen::Vector3d n = map.normals[j].template cast<double>();
        if (!(n.squaredNorm() > 0.5)) continue;  // undefined normal
        const double r = n.dot(pd - qd);
        const double w = config.kernel.weight(r);
        plane.add(pd, n, w);
        Vector6d J;
        J << n, pd.cross(n);
        g += (w * r) * J;
        sq_error += r * r;
      } else {
        const double w = config.kernel.weight(std::sqrt(nn.squared_distance));
        wsum += w;
        sum_p += w * pd;
        sum_q += w * qd;
        sum_pq.noalias() += w * pd * qd.transpose();
        sum_pp.noalias() += w * pd * pd.transpose();
        sq_error += nn.squared_distance;
        if (normals) plane.add(pd, map.normals[j].template cast<double>(), w);
      }
      ++matched;
    }
    result.correspondences = matched;
    if (matched < config.min_correspondences || matched == 0) {
      result.termination = Termination::TooFewCorrespondences;
      result.pose = T;
      return result;
    }
    const double mse = sq_error / matched;
    result.rmse = std::sqrt(mse);
    last_plane = plane;

    Vector6d delta;
    Pose3 D = Pose3::Identity();  // point-to-point: the exact closed-form increment
    if constexpr (kPointToPlane) {
      last_information = plane.information();
      // Levenberg-style damping keeps a nearly singular system (one plane) bounded; true
      // degeneracy is judged on the undamped information after the loop.
      Matrix6d Hd = last_information;
      Hd.diagonal().array() += 1e-9 * (1.0 + last_information.trace());
      delta = -Hd.ldlt().solve(g);
    } else {
      if (!(wsum > 0.0)) {
        result.termination = Termination::TooFewCorrespondences;
        result.pose = T;
        return result;
      }
      const Eigen::Vector3d mean_p = sum_p / wsum, mean_q = sum_q / wsum;
      const Eigen::Matrix3d C = sum_pq / wsum - mean_p * mean_q.transpose();
      // Rotation maximising sum w (q - mq)^T R (p - mp) = tr(R C): R = V diag(1, 1, d) U^T
      // for C = U S V^T, d = det(V U^T) guarding against a reflection (Umeyama 1991).
      const Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Vector3d d(1.0, 1.0, (svd.matrixV() * svd.matrixU().transpose()).determinant());
      const Eigen::Matrix3d Rd = svd.matrixV() * d.asDiagonal() * svd.matrixU().transpose();
      const Eigen::Vector3d td = mean_q - Rd * mean_p;
      const Eigen::AngleAxisd aa(Rd);
      delta << td, aa.angle() * aa.axis();
      D.linear() = Rd;
      D.translation() = td;
      // Information of the point-to-point residual: J = [I3, -[p]x] for the left perturbation.
      last_information.setZero();
      last_information.topLeftCorner<3, 3>() = wsum * Eigen::Matrix3d::Identity();
      last_information.topRightCorner<3, 3>() = -detail::skew(sum_p);
      last_information.bottomLeftCorner<3, 3>() = detail::skew(sum_p);
      last_information.bottomRightCorner<3, 3>() =
          sum_pp.trace() * Eigen::Matrix3d::Identity() - sum_pp;
    }
    if (!delta.allFinite()) {
      result.termination = Termination::Degenerate;
      result.pose = T;
      return result;
    }
    T = kPointToPlane ? detail::applyLeftIncrement(T, delta) : orthonormalized(D * T);

    const double step_t = delta.head<3>().norm();
    const double step_r = delta.tail<3>().norm();
    if (step_t < config.translation_epsilon && step_r < config.rotation_epsilon) {
      result.termination = Termination::Converged;
      break;
    }
    if (previous_mse >= 0.0 &&
        std::abs(previous_mse - mse) <= config.relative_error_epsilon * previous_mse) {
      result.termination = Termination::ErrorPlateau;
      break;
    }
    previous_mse = mse;
    if (std::chrono::duration<double>(Clock::now() - start).count() > config.max_time) {
      result.termination = Termination::TimeLimit;
      break;
    }
    result.termination = Termination::MaxIterations;
  }

  if ((kPointToPlane || normals) && result.usable() &&
      last_plane.degenerate(config.min_information_ratio)) {
    result.termination = Termination::Degenerate;
  }
  result.pose = T;
  result.information = last_information;
  if (!isFinite(result.pose)) {
    result.pose = guess;
    result.termination = Termination::InvalidInput;
  }
  return result;
}

}  // namespace drl
