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
// The iteration and its termination are the shared loop of drl/registration/gauss_newton.hpp.
//
// Degeneracy (a single plane, two planes, a corridor) is judged on the point-to-plane
// information (drl/registration/plane_information.hpp; from the map normals, for PointToPoint
// too when the map has normals, since the point-to-point information is regular for any three
// non-collinear points even on a plane).

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "drl/core/configured.hpp"
#include "drl/core/pose.hpp"
#include "drl/registration/correspondences.hpp"
#include "drl/registration/gauss_newton.hpp"
#include "drl/registration/icp_3d_config.hpp"
#include "drl/registration/objectives.hpp"
#include "drl/registration/plane_information.hpp"
#include "drl/registration/registration_result.hpp"
#include "drl/registration/rigid_fit.hpp"
#include "drl/registration/robust_kernel.hpp"
#include "drl/registration/se3_increment.hpp"
#include "drl/search/spatial_map.hpp"

namespace drl {

template <class Objective = PointToPlane>
class Icp3 : public Configured<Icp3Config> {
 public:
  static_assert(std::is_same_v<Objective, PointToPoint> || std::is_same_v<Objective, PointToPlane>,
                "Icp3 objectives: PointToPoint or PointToPlane");
  static constexpr bool kPointToPlane = std::is_same_v<Objective, PointToPlane>;
  using Configured<Icp3Config>::Configured;

  /// Aligns `source` (points in the sensor frame) to the map starting from `guess` (sensor in
  /// map). Non-finite source points are skipped.
  template <class Search>
  RegistrationResult align(const SpatialMap<Search>& map,
                           const std::vector<Eigen::Vector3f>& source, const Pose3& guess) const;
};

// ---------------------------------------------------------------------------------------------

namespace detail {

/// One Icp3 iteration for the shared loop (drl/registration/gauss_newton.hpp).
template <bool kPointToPlane, class Search>
struct Icp3Problem {
  const SpatialMap<Search>& map;
  const std::vector<Eigen::Vector3f>& source;
  const Icp3Config& config;
  float max_d2;
  bool normals;
  PlaneInformation plane{};  // the point-to-plane system (and degeneracy test)
  Vector6d g = Vector6d::Zero();
  // Point-to-point accumulators: weighted sums of p, q, p q^T and p p^T.
  double wsum = 0.0;
  Eigen::Vector3d sum_p = Eigen::Vector3d::Zero(), sum_q = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_pq = Eigen::Matrix3d::Zero(), sum_pp = Eigen::Matrix3d::Zero();
  Matrix6d last_information = Matrix6d::Zero();

  Linearisation linearise(const Pose3& T) {
    const Eigen::Matrix3f R = T.linear().cast<float>();
    const Eigen::Vector3f t = T.translation().cast<float>();
    plane = PlaneInformation{};
    g.setZero();
    wsum = 0.0;
    sum_p.setZero();
    sum_q.setZero();
    sum_pq.setZero();
    sum_pp.setZero();
    double sq_error = 0.0;
    std::uint32_t matched = 0;
    auto accumulate = [&](std::size_t j, const Eigen::Vector3f& p, float squared_distance) {
      const Eigen::Vector3d pd = p.cast<double>();
      const Eigen::Vector3d qd = map.points[j].template cast<double>();
      if constexpr (kPointToPlane) {
        const Eigen::Vector3d n = map.normals[j].template cast<double>();
        if (!(n.squaredNorm() > 0.5)) return;  // undefined normal
        const double r = n.dot(pd - qd);
        const double w = config.kernel.weight(r);
        plane.add(pd, n, w);
        Vector6d J;
        J << n, pd.cross(n);
        g += (w * r) * J;
        sq_error += r * r;
      } else {
        const double w = config.kernel.weight(std::sqrt(squared_distance));
        wsum += w;
        sum_p += w * pd;
        sum_q += w * qd;
        sum_pq.noalias() += w * pd * qd.transpose();
        sum_pp.noalias() += w * pd * pd.transpose();
        sq_error += squared_distance;
        if (normals) plane.add(pd, map.normals[j].template cast<double>(), w);
      }
      ++matched;
    };
    forEachCorrespondence(map, source, R, t, max_d2, accumulate);
    const double mse = sq_error / matched;
    return {matched, mse, std::sqrt(mse)};
  }

  Step<Pose3> step(const Pose3& T) {
    Vector6d delta;
    Pose3 next;
    if constexpr (kPointToPlane) {
      last_information = plane.information();
      // Levenberg-style damping keeps a nearly singular system (one plane) bounded; true
      // degeneracy is judged on the undamped information after the loop.
      Matrix6d Hd = last_information;
      Hd.diagonal().array() += 1e-9 * (1.0 + last_information.trace());
      delta = -Hd.ldlt().solve(g);
      if (!delta.allFinite()) return {T, 0.0, 0.0, false, Termination::Degenerate};
      next = applyLeftIncrement(T, delta);
    } else {
      if (!(wsum > 0.0)) return {T, 0.0, 0.0, false, Termination::TooFewCorrespondences};
      const Eigen::Vector3d mean_p = sum_p / wsum, mean_q = sum_q / wsum;
      // The exact closed-form increment: the weighted rigid fit of the correspondences
      // (drl/registration/rigid_fit.hpp).
      const Pose3 D =
          rigidFitFromCovariance(mean_p, mean_q, sum_pq / wsum - mean_p * mean_q.transpose());
      const Eigen::AngleAxisd aa(D.linear());
      delta << D.translation(), aa.angle() * aa.axis();
      // Information of the point-to-point residual: J = [I3, -[p]x] for the left perturbation.
      last_information.setZero();
      last_information.topLeftCorner<3, 3>() = wsum * Eigen::Matrix3d::Identity();
      last_information.topRightCorner<3, 3>() = -skew(sum_p);
      last_information.bottomLeftCorner<3, 3>() = skew(sum_p);
      last_information.bottomRightCorner<3, 3>() =
          sum_pp.trace() * Eigen::Matrix3d::Identity() - sum_pp;
      if (!delta.allFinite()) return {T, 0.0, 0.0, false, Termination::Degenerate};
      next = orthonormalized(D * T);
    }
    return {next, delta.head<3>().norm(), delta.tail<3>().norm()};
  }
};

}  // namespace detail

template <class Objective>
template <class Search>
RegistrationResult Icp3<Objective>::align(const SpatialMap<Search>& map,
                                          const std::vector<Eigen::Vector3f>& source,
                                          const Pose3& guess) const {
  const auto start = ConvergenceCriteria::Clock::now();
  RegistrationResult result = initialResult(guess);
  if (!registrable(map, source, guess)) return result;  // InvalidInput
  const bool normals = map.hasNormals();
  if constexpr (kPointToPlane) {
    if (!normals) return result;
  }

  Pose3 T = orthonormalized(guess);
  detail::Icp3Problem<kPointToPlane, Search> problem{
      map, source, config, config.max_correspondence_distance * config.max_correspondence_distance,
      normals};
  if (!gaussNewton(ConvergenceCriteria::of(config, 1), start, T, problem, result)) return result;

  finishRegistration(result, T, guess, problem.last_information, [&] {
    return (kPointToPlane || normals) && problem.plane.degenerate(config.min_information_ratio);
  });
  return result;
}

}  // namespace drl
