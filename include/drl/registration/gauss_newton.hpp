#pragma once
// The optimiser loop shared by the iterative registrations (Icp2, Icp3, Gicp; Ndt3 uses its
// criteria and result filling around its own Levenberg-Marquardt acceptance test): each
// iteration linearises the objective at the current pose (correspondences + normal equations,
// per method), solves for the increment and applies it, then checks the termination criteria
// of the paper's section 2.4 in a fixed order:
//   1. too few correspondences                       -> TooFewCorrespondences (pose so far)
//   2. the solve failed (non-finite increment, ...)  -> as the method reports (pose so far)
//   3. increment below translation and rotation eps  -> Converged
//   4. mean error changed by <= relative eps         -> ErrorPlateau
//   5. wall time above max_time                      -> TimeLimit
//   6. otherwise, after max_iterations               -> MaxIterations
// The method is a compile-time Problem (no virtual call, no std::function, nothing allocated):
//   detail::Linearisation linearise(const PoseT& T);    normal equations at T
//   detail::Step<PoseT>   step(const PoseT& T);          increment solved, applied to T
// finishRegistration() then judges degeneracy and fills the pose and information.

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "drl/core/pose.hpp"
#include "drl/registration/registration_result.hpp"

namespace drl {

/// When an iterative registration stops (the fields of every registration config).
struct ConvergenceCriteria {
  using Clock = std::chrono::steady_clock;
  int max_iterations = 50;
  double translation_epsilon = 1e-5;     // m
  double rotation_epsilon = 1e-5;        // rad
  double relative_error_epsilon = 1e-6;  // relative change of the mean error
  double max_time = 0.1;                 // s of wall time, from the start of align()
  std::uint32_t min_correspondences = 1;

  /// The criteria of a config with the fields above; min_correspondences is at least
  /// `at_least`.
  template <class Config>
  static ConvergenceCriteria of(const Config& c, std::uint32_t at_least = 0) {
    return {
        c.max_iterations,   c.translation_epsilon,
        c.rotation_epsilon, c.relative_error_epsilon,
        c.max_time,         c.min_correspondences < at_least ? at_least : c.min_correspondences};
  }

  bool smallStep(double translation, double rotation) const {
    return translation < translation_epsilon && rotation < rotation_epsilon;
  }
  /// The mean error changed by at most relative_error_epsilon of the previous one (previous < 0:
  /// first iteration).
  bool plateau(double previous, double current) const {
    return previous >= 0.0 && std::abs(previous - current) <= relative_error_epsilon * previous;
  }
  bool timeUp(Clock::time_point start) const {
    return std::chrono::duration<double>(Clock::now() - start).count() > max_time;
  }
};

namespace detail {

/// What the linearisation at one pose reports.
struct Linearisation {
  std::uint32_t matched = 0;  // correspondences used
  double error = 0.0;         // the mean error compared between iterations (plateau test)
  double rmse = 0.0;          // reported in the result
};

/// The solved increment: the pose it leads to and its translation / rotation sizes, or why
/// there is none (then the loop stops with that termination and the current pose).
template <class PoseT>
struct Step {
  PoseT pose;
  double translation = 0.0;  // m
  double rotation = 0.0;     // rad
  bool ok = true;
  Termination failure = Termination::Degenerate;
};

inline Pose3 asPose3(const Pose3& p) { return p; }
inline Pose3 asPose3(const Pose2& p) { return toPose3(p); }

}  // namespace detail

/// Runs the loop from T (updated in place). Returns false when it stopped early on steps 1-2
/// (result.pose is then set, the result complete), true when the caller finishes the result.
template <class PoseT, class Problem>
bool gaussNewton(const ConvergenceCriteria& c, ConvergenceCriteria::Clock::time_point start,
                 PoseT& T, Problem& problem, RegistrationResult& result) {
  double previous_error = -1.0;
  for (int it = 0; it < c.max_iterations; ++it) {
    result.iterations = it + 1;
    const detail::Linearisation lin = problem.linearise(T);
    result.correspondences = lin.matched;
    if (lin.matched < c.min_correspondences) {
      result.termination = Termination::TooFewCorrespondences;
      result.pose = detail::asPose3(T);
      return false;
    }
    result.rmse = lin.rmse;
    const detail::Step<PoseT> step = problem.step(T);
    if (!step.ok) {
      result.termination = step.failure;
      result.pose = detail::asPose3(T);
      return false;
    }
    T = step.pose;
    if (c.smallStep(step.translation, step.rotation)) {
      result.termination = Termination::Converged;
      break;
    }
    if (c.plateau(previous_error, lin.error)) {
      result.termination = Termination::ErrorPlateau;
      break;
    }
    previous_error = lin.error;
    if (c.timeUp(start)) {
      result.termination = Termination::TimeLimit;
      break;
    }
    result.termination = Termination::MaxIterations;
  }
  return true;
}

/// Fills the result once the loop has ended: Degenerate when the pose is usable but
/// `degenerate()` says some motion is unobserved, the pose and the information (top-left block),
/// and `fallback` with InvalidInput should the pose have turned non-finite.
template <class Information, class Degenerate>
void finishRegistration(RegistrationResult& result, const Pose3& pose, const Pose3& fallback,
                        const Eigen::MatrixBase<Information>& information,
                        Degenerate&& degenerate) {
  if (result.usable() && degenerate()) result.termination = Termination::Degenerate;
  result.pose = pose;
  result.information
      .topLeftCorner<Information::RowsAtCompileTime, Information::ColsAtCompileTime>() =
      information;
  if (!isFinite(result.pose)) {
    result.pose = fallback;
    result.termination = Termination::InvalidInput;
  }
}

}  // namespace drl
