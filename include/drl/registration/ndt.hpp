#pragma once
// 3D point-to-distribution NDT (Magnusson, "The three-dimensional normal-distributions
// transform", PhD thesis, Orebro 2009, chapter 6; after Biber & Strasser 2003). The map is
// summarised once, in prepare(map), by one Gaussian (mean, regularised covariance) per voxel of
// `resolution` holding at least min_points_per_cell points. A source point x at the pose T
// scores, with every cell of its neighbourhood,
//   -d1 exp(-d2/2 (T x - mu)^T Sigma^-1 (T x - mu))             (Magnusson eq. 6.9)
// where d1, d2 fit a Gaussian plus a uniform outlier floor (outlier_ratio, eq. 6.8). The summed
// score is maximised over SE(3) with a left perturbation T <- Exp(delta) T by Levenberg-
// Marquardt: the gradient is exact (eq. 6.12); the Hessian keeps eq. 6.13's positive
// J^T Sigma^-1 J term and drops the two terms that vanish near the optimum and make it
// indefinite, so each step is a descent direction; a step that lowers the score is undone and
// the damping raised, so the score never gets worse.
//
// Neighbourhood: the point's cell plus its 6 face neighbours by default (Direct7; Magnusson
// discusses 1, 7 and 27 cells, section 6.2.1), so a point near a cell border still sees the
// Gaussian of the surface across it. Covariances are regularised as in Magnusson section 6.2:
// eigenvalues below min_eigenvalue_ratio times the largest are raised to it (planar cells stay
// invertible). Cells with too few points are not created.
//
// Reported like the other 3D policies: correspondences are the source points with at least one
// cell, rmse the distance to the plane (mean, smallest-eigenvalue normal) of the best-scoring
// cell and information the point-to-plane information with those normals (deciding
// Degenerate). align() is const and allocation-free. The termination criteria and the result
// filling are those of registration/gauss_newton.hpp; the iteration is its own because a
// Levenberg-Marquardt step is accepted only when it lowers the score.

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
#include "drl/registration/se3_increment.hpp"
#include "drl/search/spatial_map.hpp"
#include "drl/search/voxel_hash.hpp"

namespace drl {

enum class NdtNeighbourhood : std::uint8_t {
  Direct1,   // the point's own cell
  Direct7,   // plus the 6 face neighbours
  Direct27,  // the whole 3x3x3 block
};

struct NdtConfig {
  float resolution = 0.2f;                // m, cell size (used by prepare)
  std::uint32_t min_points_per_cell = 6;  // cells with fewer points are skipped
  double min_eigenvalue_ratio = 0.01;     // covariance regularisation (Magnusson 6.2)
  double outlier_ratio = 0.55;            // uniform part of the mixture (PCL's default)
  NdtNeighbourhood neighbourhood = NdtNeighbourhood::Direct7;
  int max_iterations = 50;
  double translation_epsilon = 1e-5;       // m
  double rotation_epsilon = 1e-5;          // rad
  double relative_error_epsilon = 1e-7;    // relative change of the score
  double max_time = 0.1;                   // s of wall time
  std::uint32_t min_correspondences = 20;  // source points with at least one cell
  double min_information_ratio = 1e-2;     // as Icp3Config
};

class Ndt3 : public Configured<NdtConfig> {
 public:
  using Configured::Configured;

  /// Builds the cell Gaussians at config.resolution (once per map; the Localizer calls it).
  template <class Search>
  void prepare(const SpatialMap<Search>& map) {
    prepareCells(map.points);
    prepared_ = detail::MapKey::of(map);
  }

  /// Aligns `source` (sensor frame) to the prepared map starting from `guess`. Non-finite
  /// source points are skipped. Throws drl::Error when prepare(map) was not called for `map`.
  template <class Search>
  RegistrationResult align(const SpatialMap<Search>& map,
                           const std::vector<Eigen::Vector3f>& source, const Pose3& guess) const;

  std::size_t cellCount() const { return cells_.size(); }

 private:
  struct Cell {
    Eigen::Vector3d mean;
    Eigen::Matrix3d information;  // regularised covariance, inverted
    Eigen::Vector3d normal;       // eigenvector of the smallest eigenvalue
  };

  /// Score, gradient, Gauss-Newton Hessian and the reporting quantities at one pose.
  struct Evaluation {
    double score = 0.0;  // sum of d1 exp(...) <= 0, lower is better
    detail::Vector6d gradient = detail::Vector6d::Zero();
    detail::Matrix6d hessian = detail::Matrix6d::Zero();
    detail::PlaneInformation plane;
    double plane_sq = 0.0;
    std::uint32_t matched = 0;
  };

  // Templates over the point lists (always std::vector<Eigen::Vector3f> here) so that their
  // eigen-decompositions and Hessians are compiled only where NDT runs, not in every file that
  // includes this header.
  template <class Points>
  void prepareCells(const Points& points);
  template <class Points>
  Evaluation evaluate(const Points& source, const Pose3& T) const;

  bool cellKey(const Eigen::Vector3d& p, std::int32_t v[3]) const {
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor(p[a] / resolution_);
      // Cell keys hold +-2^20 per axis; also rejects NaN.
      if (!(f > -detail::VoxelKey::kLimit + 2.0 && f < detail::VoxelKey::kLimit - 2.0))
        return false;
      v[a] = static_cast<std::int32_t>(f);
    }
    return true;
  }

  std::vector<Cell> cells_;
  detail::VoxelKeyTable table_;  // cell key -> index in cells_
  double resolution_ = 0.2;      // as prepared
  double d1_ = 0.0, d2_ = 0.0;
  detail::MapKey prepared_;
  bool is_prepared_ = false;
};

// ---------------------------------------------------------------------------------------------

template <class Points>
void Ndt3::prepareCells(const Points& points) {
  if (!(config.resolution > 0.0f)) throw Error("ndt: resolution must be positive");
  if (!(config.outlier_ratio > 0.0 && config.outlier_ratio < 1.0)) {
    throw Error("ndt: outlier_ratio must be in (0, 1)");
  }
  resolution_ = config.resolution;
  cells_.clear();
  table_.clear();

  struct Accumulator {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sum_sq = Eigen::Matrix3d::Zero();
    std::uint32_t count = 0;
    std::int32_t key[3];
  };
  std::vector<Accumulator> acc;
  detail::VoxelKeyTable acc_table;
  for (const Eigen::Vector3f& pf : points) {
    const Eigen::Vector3d p = pf.cast<double>();
    std::int32_t v[3];
    if (!cellKey(p, v)) continue;
    const auto next = static_cast<std::int32_t>(acc.size());
    const std::int32_t k = acc_table.insert(detail::VoxelKey::pack(v[0], v[1], v[2]), next);
    if (k == next) {
      acc.emplace_back();
      acc.back().key[0] = v[0];
      acc.back().key[1] = v[1];
      acc.back().key[2] = v[2];
    }
    Accumulator& a = acc[static_cast<std::size_t>(k)];
    a.sum += p;
    a.sum_sq.noalias() += p * p.transpose();
    ++a.count;
  }

  const std::uint32_t min_points = std::max<std::uint32_t>(config.min_points_per_cell, 4);
  for (const Accumulator& a : acc) {
    if (a.count < min_points) continue;
    const double n = a.count;
    const Eigen::Vector3d mean = a.sum / n;
    const Eigen::Matrix3d cov = (a.sum_sq - n * mean * mean.transpose()) / (n - 1.0);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    Eigen::Vector3d ev = es.eigenvalues();  // ascending
    if (!(ev(2) > 1e-12)) continue;         // all points (nearly) coincide
    for (int i = 0; i < 2; ++i) ev(i) = std::max(ev(i), config.min_eigenvalue_ratio * ev(2));
    const Eigen::Matrix3d& V = es.eigenvectors();
    Cell c;
    c.mean = mean;
    c.information = V * ev.cwiseInverse().asDiagonal() * V.transpose();
    c.normal = V.col(0).normalized();
    table_.insert(detail::VoxelKey::pack(a.key[0], a.key[1], a.key[2]),
                  static_cast<std::int32_t>(cells_.size()));
    cells_.push_back(c);
  }

  // Gaussian-plus-uniform fit of Magnusson eq. 6.8 (as in PCL's NormalDistributionsTransform):
  // c1 weights the Gaussian, c2 the uniform density over a cell.
  const double c1 = 10.0 * (1.0 - config.outlier_ratio);
  const double c2 = config.outlier_ratio / (resolution_ * resolution_ * resolution_);
  const double d3 = -std::log(c2);
  d1_ = -std::log(c1 + c2) - d3;
  d2_ = -2.0 * std::log((-std::log(c1 * std::exp(-0.5) + c2) - d3) / d1_);
  is_prepared_ = true;  // prepare(map) records which map
}

template <class Points>
Ndt3::Evaluation Ndt3::evaluate(const Points& source, const Pose3& T) const {
  static constexpr std::int32_t kOffsets7[7][3] = {{0, 0, 0},  {1, 0, 0}, {-1, 0, 0}, {0, 1, 0},
                                                   {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  Evaluation out;
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d t = T.translation();
  const int count = config.neighbourhood == NdtNeighbourhood::Direct1   ? 1
                    : config.neighbourhood == NdtNeighbourhood::Direct7 ? 7
                                                                        : 27;
  for (const Eigen::Vector3f& s : source) {
    if (!s.allFinite()) continue;
    const Eigen::Vector3d p = R * s.cast<double>() + t;
    std::int32_t v[3];
    if (!cellKey(p, v)) continue;
    Eigen::Matrix<double, 3, 6> J;  // d(T x)/d(delta) = [I, -[p]x]
    J << Eigen::Matrix3d::Identity(), -detail::skew(p);
    double best_e = 0.0;
    const Cell* best = nullptr;
    for (int k = 0; k < count; ++k) {
      std::int32_t o[3];
      if (count == 27) {
        o[0] = k % 3 - 1;
        o[1] = (k / 3) % 3 - 1;
        o[2] = k / 9 - 1;
      } else {
        o[0] = kOffsets7[k][0];
        o[1] = kOffsets7[k][1];
        o[2] = kOffsets7[k][2];
      }
      const std::int32_t c =
          table_.find(detail::VoxelKey::pack(v[0] + o[0], v[1] + o[1], v[2] + o[2]));
      if (c < 0) continue;
      const Cell& cell = cells_[static_cast<std::size_t>(c)];
      const Eigen::Vector3d x = p - cell.mean;
      const Eigen::Vector3d Cx = cell.information * x;
      const double exponent = 0.5 * d2_ * x.dot(Cx);
      // Below exp(-30) ~ 1e-13 a cell adds nothing measurable: skip its derivatives.
      if (!(exponent >= 0.0 && exponent < 30.0)) continue;
      const double e = std::exp(-exponent);
      out.score += d1_ * e;
      // d/d(delta) of d1 exp(-d2/2 x^T C x) = -d1 d2 e (J^T C x); -d1 d2 e > 0 (d1 < 0).
      const double w = -d1_ * d2_ * e;
      const Eigen::Matrix<double, 6, 3> JtC = J.transpose() * cell.information;
      out.gradient.noalias() += w * (JtC * x);
      out.hessian.noalias() += w * (JtC * J);
      if (e > best_e) {
        best_e = e;
        best = &cell;
      }
    }
    if (best != nullptr) {
      ++out.matched;
      const double r = best->normal.dot(p - best->mean);
      out.plane_sq += r * r;
      out.plane.add(p, best->normal, best_e);
    }
  }
  return out;
}

template <class Search>
RegistrationResult Ndt3::align(const SpatialMap<Search>& map,
                               const std::vector<Eigen::Vector3f>& source,
                               const Pose3& guess) const {
  const auto start = ConvergenceCriteria::Clock::now();
  const ConvergenceCriteria criteria = ConvergenceCriteria::of(config, 1);
  RegistrationResult result = initialResult(guess);
  if (!registrable(map, source, guess)) return result;  // InvalidInput
  if (!is_prepared_ || !prepared_.matches(map)) {
    throw Error("ndt: prepare(map) was not called for this map");
  }
  if (cells_.empty()) return result;  // no cell had enough points: nothing to align to

  Pose3 T = orthonormalized(guess);
  Evaluation current = evaluate(source, T);
  double lambda = 1e-4;  // Marquardt damping, relative to the Hessian's diagonal
  result.termination = Termination::MaxIterations;
  for (int it = 0; it < criteria.max_iterations; ++it) {
    if (current.matched < criteria.min_correspondences) {
      result.termination = Termination::TooFewCorrespondences;
      break;
    }
    result.iterations = it + 1;
    detail::Matrix6d A = current.hessian;
    A.diagonal() += lambda * current.hessian.diagonal() +
                    detail::Vector6d::Constant(1e-12 * (1.0 + current.hessian.trace()));
    const detail::Vector6d delta = -A.ldlt().solve(current.gradient);
    if (!delta.allFinite()) {
      result.termination = Termination::Degenerate;
      break;
    }
    const bool small = criteria.smallStep(delta.head<3>().norm(), delta.tail<3>().norm());
    const Pose3 candidate = detail::applyLeftIncrement(T, delta);
    Evaluation trial = evaluate(source, candidate);
    if (trial.matched >= config.min_correspondences && trial.score < current.score) {
      const double change = current.score - trial.score;
      T = candidate;
      current = trial;
      lambda = std::max(lambda * 0.3, 1e-9);
      if (small) {
        result.termination = Termination::Converged;
        break;
      }
      // Relative to the accepted score (the score is negative, the change positive).
      if (change <= criteria.relative_error_epsilon * std::abs(current.score)) {
        result.termination = Termination::ErrorPlateau;
        break;
      }
    } else {
      // The step made it worse: retreat towards gradient descent with a shorter step.
      if (small) {
        result.termination = Termination::Converged;
        break;
      }
      lambda *= 10.0;
    }
    if (criteria.timeUp(start)) {
      result.termination = Termination::TimeLimit;
      break;
    }
  }

  result.correspondences = current.matched;
  if (current.matched > 0) result.rmse = std::sqrt(current.plane_sq / current.matched);
  finishRegistration(result, T, guess, current.plane.information(),
                     [&] { return current.plane.degenerate(config.min_information_ratio); });
  return result;
}

}  // namespace drl
