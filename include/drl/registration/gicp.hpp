#pragma once
// Generalized ICP (Segal, Haehnel & Thrun, "Generalized-ICP", RSS 2009), plane-to-plane
// variant. Every point gets a covariance from its k nearest neighbours, regularised to a plane:
// eigenvalues replaced by (epsilon, 1, 1) along (normal, tangents) (Segal section III.B). A
// correspondence (nearest map point within range) contributes the Mahalanobis residual
//   e^T (C_q + R C_p R^T)^-1 e,  e = R p + t - q,
// minimised by Gauss-Newton on SE(3) with a left perturbation (one step per association, as
// fast_gicp does, instead of Segal's inner BFGS; the combined covariance is held fixed within a
// step).
//
// Split of the work: map covariances are computed once in prepare(map) (k-nearest neighbours
// over the map); source covariances in every align() with a kd-tree (search/kdtree.hpp) rebuilt
// on the source in reused buffers (the only per-call cost beyond ICP's; nothing allocates once
// the buffers have grown). The iteration is the shared loop of registration/gauss_newton.hpp.
// align() is const but uses that mutable scratch: one Gicp must not align from two threads at once.
//
// Reported like the other 3D policies: rmse is the point-to-plane distance to the map point's
// plane (m) and information the point-to-plane information of the final iteration, whose
// eigenvalues also decide Degenerate; the GICP Hessian itself is not reported because Segal's
// unit covariances give it no physical scale.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drl/core/configured.hpp"
#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/registration/gauss_newton.hpp"
#include "drl/registration/map_key.hpp"
#include "drl/registration/plane_information.hpp"
#include "drl/registration/registration_result.hpp"
#include "drl/registration/robust_kernel.hpp"
#include "drl/registration/se3_increment.hpp"
#include "drl/search/kdtree.hpp"
#include "drl/search/spatial_map.hpp"

namespace drl {

struct GicpConfig {
  float max_correspondence_distance = 0.3f;  // m (also bounded by the map search's range)
  int max_iterations = 50;
  double translation_epsilon = 1e-5;     // m
  double rotation_epsilon = 1e-5;        // rad
  double relative_error_epsilon = 1e-6;  // relative change of the mean Mahalanobis error
  double max_time = 0.1;                 // s of wall time
  std::uint32_t min_correspondences = 20;
  /// On the Euclidean correspondence distance (m).
  RobustKernel kernel{RobustKernelType::Huber, 0.05};
  int k_neighbours = 20;                // Segal et al. use 20
  float neighbour_radius = 0.5f;        // m, neighbours beyond are ignored
  int min_neighbours = 5;               // points with fewer neighbours get no covariance (skipped)
  double plane_epsilon = 1e-3;          // the regularised eigenvalue along the normal
  double min_information_ratio = 1e-2;  // as Icp3Config
};

namespace detail {

/// Plane-regularised covariance of each point's neighbourhood (Segal et al. 2009, III.B):
/// V diag(epsilon, 1, 1) V^T with V the eigenvectors of the sample covariance, normal V.col(0).
/// Points with fewer than min_neighbours get a zero covariance and a zero normal (invalid).
/// A template (over the point list and its kd-tree) so that the eigen-decompositions are compiled
/// only where GICP runs, not in every file that includes this header.
template <class Points, class Tree>
void planeCovariances(const Points& points, const Tree& tree, const GicpConfig& c,
                      std::vector<Eigen::Matrix3f>& covariances,
                      std::vector<Eigen::Vector3f>& normals,
                      std::vector<typename Tree::Neighbour>& scratch) {
  covariances.resize(points.size());
  normals.resize(points.size());
  const Eigen::Vector3d reg(c.plane_epsilon, 1.0, 1.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    tree.knn(points[i], c.k_neighbours, c.neighbour_radius, scratch);
    if (static_cast<int>(scratch.size()) < std::max(3, c.min_neighbours)) {
      covariances[i].setZero();
      normals[i].setZero();
      continue;
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& n : scratch) mean += tree.point(n.index).template cast<double>();
    mean /= static_cast<double>(scratch.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const auto& n : scratch) {
      const Eigen::Vector3d d = tree.point(n.index).template cast<double>() - mean;
      C.noalias() += d * d.transpose();
    }
    C /= static_cast<double>(scratch.size());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(C);
    const Eigen::Matrix3d& V = es.eigenvectors();  // eigenvalues ascending: col 0 = normal
    covariances[i] = (V * reg.asDiagonal() * V.transpose()).cast<float>();
    normals[i] = V.col(0).normalized().cast<float>();
  }
}

}  // namespace detail

class Gicp : public Configured<GicpConfig> {
 public:
  using Configured::Configured;

  /// Computes the map covariances (once per map; the Localizer calls it on setMap).
  template <class Search>
  void prepare(const SpatialMap<Search>& map) {
    KdTree3 tree;
    tree.build(map.points, config.neighbour_radius);
    detail::planeCovariances(map.points, tree, config, map_covariances_, map_normals_, neighbours_);
    prepared_ = detail::MapKey::of(map);
    is_prepared_ = true;
  }

  /// Aligns `source` (sensor frame) to the prepared map starting from `guess`. Non-finite
  /// source points are skipped. Throws drl::Error when prepare(map) was not called for `map`.
  template <class Search>
  RegistrationResult align(const SpatialMap<Search>& map,
                           const std::vector<Eigen::Vector3f>& source, const Pose3& guess) const;

  /// Per-point map normals from the covariances (zero where undefined), after prepare().
  const std::vector<Eigen::Vector3f>& mapNormals() const { return map_normals_; }

 private:
  std::vector<Eigen::Matrix3f> map_covariances_;
  std::vector<Eigen::Vector3f> map_normals_;
  detail::MapKey prepared_;
  bool is_prepared_ = false;
  // Per-call scratch, reused (see the header comment on threads).
  mutable std::vector<Eigen::Vector3f> source_;
  mutable std::vector<Eigen::Matrix3f> source_covariances_;
  mutable std::vector<Eigen::Vector3f> source_normals_;
  mutable KdTree3 source_tree_;
  mutable std::vector<KdTree3::Neighbour> neighbours_;
};

// ---------------------------------------------------------------------------------------------

namespace detail {

/// One GICP iteration for the shared loop (drl/registration/gauss_newton.hpp): the
/// Mahalanobis residual of Segal et al. 2009, eq. 2, with the combined covariance held fixed.
template <class Search>
struct GicpProblem {
  const SpatialMap<Search>& map;
  const std::vector<Eigen::Vector3f>& source;
  const std::vector<Eigen::Matrix3f>& source_covariances;
  const std::vector<Eigen::Vector3f>& source_normals;
  const std::vector<Eigen::Matrix3f>& map_covariances;
  const std::vector<Eigen::Vector3f>& map_normals;
  const GicpConfig& config;
  float max_d2;
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  PlaneInformation plane{};

  Linearisation linearise(const Pose3& T) {
    const Eigen::Matrix3d Rd = T.linear();
    const Eigen::Matrix3f R = Rd.cast<float>();
    const Eigen::Vector3f t = T.translation().cast<float>();
    H.setZero();
    g.setZero();
    plane = PlaneInformation{};
    double mahalanobis = 0.0, plane_sq = 0.0;
    std::uint32_t matched = 0;
    for (std::size_t i = 0; i < source.size(); ++i) {
      if (!(source_normals[i].squaredNorm() > 0.5f)) continue;  // no covariance
      const Eigen::Vector3f p = R * source[i] + t;
      const Nearest nn = map.search.nearest(p);
      if (!nn.found() || nn.squared_distance > max_d2) continue;
      const auto j = static_cast<std::size_t>(nn.index);
      if (!(map_normals[j].squaredNorm() > 0.5f)) continue;
      const Eigen::Vector3d pd = p.cast<double>();
      const Eigen::Vector3d e = pd - map.points[j].template cast<double>();
      const Eigen::Matrix3d C = map_covariances[j].cast<double>() +
                                Rd * source_covariances[i].cast<double>() * Rd.transpose();
      const Eigen::Matrix3d M = C.inverse();
      const double w = config.kernel.weight(std::sqrt(static_cast<double>(nn.squared_distance)));
      // e(delta) = e + dt - [p]x dtheta for the left perturbation: J = [I, -[p]x].
      Eigen::Matrix<double, 3, 6> J;
      J << Eigen::Matrix3d::Identity(), -skew(pd);
      const Eigen::Matrix<double, 6, 3> JtM = J.transpose() * M;
      H.noalias() += w * JtM * J;
      g.noalias() += w * JtM * e;
      mahalanobis += e.dot(M * e);
      const Eigen::Vector3d n = map_normals[j].cast<double>();
      const double r = n.dot(e);
      plane_sq += r * r;
      plane.add(pd, n, w);
      ++matched;
    }
    return {matched, mahalanobis / matched, std::sqrt(plane_sq / matched)};
  }

  Step<Pose3> step(const Pose3& T) const {
    Matrix6d Hd = H;
    Hd.diagonal().array() += 1e-9 * (1.0 + H.trace());
    const Vector6d delta = -Hd.ldlt().solve(g);
    if (!delta.allFinite()) return {T, 0.0, 0.0, false, Termination::Degenerate};
    return {applyLeftIncrement(T, delta), delta.head<3>().norm(), delta.tail<3>().norm()};
  }
};

}  // namespace detail

template <class Search>
RegistrationResult Gicp::align(const SpatialMap<Search>& map,
                               const std::vector<Eigen::Vector3f>& source,
                               const Pose3& guess) const {
  const auto start = ConvergenceCriteria::Clock::now();
  RegistrationResult result = initialResult(guess);
  if (!registrable(map, source, guess)) return result;  // InvalidInput
  if (!is_prepared_ || !prepared_.matches(map)) {
    throw Error("gicp: prepare(map) was not called for this map");
  }

  source_.clear();
  for (const Eigen::Vector3f& s : source) {
    if (s.allFinite()) source_.push_back(s);
  }
  if (source_.size() < config.min_correspondences || source_.empty()) {
    result.termination = Termination::TooFewCorrespondences;
    return result;
  }
  source_tree_.build(source_, config.neighbour_radius);
  detail::planeCovariances(source_, source_tree_, config, source_covariances_, source_normals_,
                           neighbours_);

  Pose3 T = orthonormalized(guess);
  detail::GicpProblem<Search> problem{
      map,
      source_,
      source_covariances_,
      source_normals_,
      map_covariances_,
      map_normals_,
      config,
      config.max_correspondence_distance * config.max_correspondence_distance};
  if (!gaussNewton(ConvergenceCriteria::of(config, 1), start, T, problem, result)) return result;

  finishRegistration(result, T, guess, problem.plane.information(),
                     [&] { return problem.plane.degenerate(config.min_information_ratio); });
  return result;
}

}  // namespace drl
