#pragma once
// 2D ICP on SE(2), exact 3 DoF (x, y, yaw): no z, roll or pitch can drift because none is
// estimated. Two objectives, chosen at compile time:
//  - PointToPoint: weighted closed-form SE(2) alignment of the correspondences each iteration
//    (Besl & McKay ICP, the paper's tracking algorithm in section 4.1);
//  - PointToLine: Gauss-Newton on the point-to-line residual n_q . (R p + t - q) (Censi's
//    PL-ICP objective), with the map's line normals.
// Correspondences come from the map's search structure (lookup grid or kd-tree), bounded by a
// radius; a robust kernel re-weights residuals. Convergence on iterations, translation and
// rotation epsilon, relative error change and a wall-time limit (paper section 2.4). All
// scratch storage is reused between calls.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "drl/core/configured.hpp"
#include "drl/core/pose.hpp"
#include "drl/registration/gauss_newton.hpp"
#include "drl/registration/icp_2d_config.hpp"
#include "drl/registration/objectives.hpp"
#include "drl/registration/registration_result.hpp"
#include "drl/registration/robust_kernel.hpp"
#include "drl/search/planar_map.hpp"

namespace drl {

template <class Objective = PointToLine>
class Icp2 : public Configured<Icp2Config> {
 public:
  static constexpr bool kPointToLine = std::is_same_v<Objective, PointToLine>;
  using Configured<Icp2Config>::Configured;

  /// Aligns `source` (points in the robot frame) to the map starting from `guess`.
  template <class Search>
  RegistrationResult align(const PlanarMap<Search>& map, const std::vector<Eigen::Vector2f>& source,
                           const Pose3& guess) const;
};

// ---------------------------------------------------------------------------------------------

namespace detail {

/// One Icp2 iteration for the shared loop (drl/registration/gauss_newton.hpp).
template <bool kPointToLine, class Search>
struct Icp2Problem {
  const PlanarMap<Search>& map;
  const std::vector<Eigen::Vector2f>& source;
  const Icp2Config& config;
  float max_d2;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  // Point-to-point accumulators (weighted centroids and cross-covariance).
  double wsum = 0.0;
  Eigen::Vector2d mean_p = Eigen::Vector2d::Zero(), mean_q = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cross = Eigen::Matrix2d::Zero();
  Eigen::Matrix3d last_information = Eigen::Matrix3d::Zero();

  Linearisation linearise(const Pose2& T) {
    const Eigen::Matrix2f R = T.linear().cast<float>();
    const Eigen::Vector2f t = T.translation().cast<float>();
    H.setZero();
    g.setZero();
    wsum = 0.0;
    mean_p.setZero();
    mean_q.setZero();
    cross.setZero();
    double sq_error = 0.0;
    std::uint32_t matched = 0;
    for (const Eigen::Vector2f& s : source) {
      const Eigen::Vector2f p = R * s + t;
      const Nearest nn = map.search.nearest(p);
      if (!nn.found() || nn.squared_distance > max_d2) continue;
      const Eigen::Vector2f& q = map.points[static_cast<std::size_t>(nn.index)];
      ++matched;
      if constexpr (kPointToLine) {
        const Eigen::Vector2f& n = map.normals[static_cast<std::size_t>(nn.index)];
        const double r = n.dot(p - q);
        const double w = config.kernel.weight(r);
        // d(residual)/d(tx, ty, theta) for a left perturbation of the pose.
        const Eigen::Vector3d J(n.x(), n.y(), n.y() * p.x() - n.x() * p.y());
        H += w * J * J.transpose();
        g += w * r * J;
        sq_error += r * r;
      } else {
        const double w = config.kernel.weight(std::sqrt(nn.squared_distance));
        const Eigen::Vector2d pd = p.cast<double>(), qd = q.cast<double>();
        wsum += w;
        mean_p += w * pd;
        mean_q += w * qd;
        cross += w * pd * qd.transpose();
        sq_error += nn.squared_distance;
        // Information of the point-to-point residual: J = [I2, perp(p)], perp(p) = (-py, px).
        H(0, 0) += w;
        H(1, 1) += w;
        H(0, 2) -= w * pd.y();
        H(1, 2) += w * pd.x();
        H(2, 2) += w * pd.squaredNorm();
      }
    }
    const double mse = sq_error / matched;
    return {matched, mse, std::sqrt(mse)};
  }

  Step<Pose2> step(const Pose2& T) {
    double dx, dy, dth;
    if constexpr (kPointToLine) {
      last_information = H;
      // Levenberg-style damping keeps a nearly singular system (a long corridor) bounded;
      // true degeneracy is judged on the undamped information after the loop.
      Eigen::Matrix3d Hd = H;
      Hd.diagonal().array() += 1e-9 * (1.0 + H.trace());
      const Eigen::Vector3d delta = -Hd.ldlt().solve(g);
      if (!delta.allFinite()) return {T, 0.0, 0.0, false, Termination::Degenerate};
      dx = delta.x();
      dy = delta.y();
      dth = delta.z();
    } else {
      mean_p /= wsum;
      mean_q /= wsum;
      const Eigen::Matrix2d C = cross / wsum - mean_p * mean_q.transpose();
      // Closed-form rotation maximising sum w q'^T R p' (2D Kabsch/Horn).
      dth = std::atan2(C(0, 1) - C(1, 0), C(0, 0) + C(1, 1));
      const Eigen::Matrix2d Rd = Eigen::Rotation2Dd(dth).toRotationMatrix();
      const Eigen::Vector2d td = mean_q - Rd * mean_p;
      dx = td.x();
      dy = td.y();
      H(2, 0) = H(0, 2);
      H(2, 1) = H(1, 2);
      last_information = H;
    }
    Pose2 next = makePose2(dx, dy, dth) * T;
    next.linear() = Eigen::Rotation2Dd(yawOf(next)).toRotationMatrix();  // keep R orthonormal
    return {next, std::hypot(dx, dy), std::abs(dth)};
  }
};

}  // namespace detail

template <class Objective>
template <class Search>
RegistrationResult Icp2<Objective>::align(const PlanarMap<Search>& map,
                                          const std::vector<Eigen::Vector2f>& source,
                                          const Pose3& guess) const {
  const auto start = ConvergenceCriteria::Clock::now();
  RegistrationResult result;
  result.pose = toPose3(toPose2(guess));
  if (!registrable(map, source, guess)) return result;  // InvalidInput
  if constexpr (kPointToLine) {
    if (!map.hasNormals()) return result;
  }

  Pose2 T = toPose2(guess);
  detail::Icp2Problem<kPointToLine, Search> problem{
      map, source, config, config.max_correspondence_distance * config.max_correspondence_distance};
  if (!gaussNewton(ConvergenceCriteria::of(config), start, T, problem, result)) return result;

  finishRegistration(result, toPose3(T), toPose3(toPose2(guess)), problem.last_information, [&] {
    // A single wall constrains only its normal direction: the smallest eigenvalue of the
    // information (relative to the largest) tells. Point-to-point information is never
    // singular with two or more points, so that objective cannot detect this.
    if constexpr (kPointToLine) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(problem.last_information);
      const Eigen::Vector3d ev = es.eigenvalues();
      return !(ev(0) > config.min_information_ratio * std::max(ev(2), 1e-12));
    } else {
      return false;
    }
  });
  return result;
}

}  // namespace drl
