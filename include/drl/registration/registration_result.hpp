#pragma once
// What every registration policy returns: a plain value type.

#include <Eigen/Core>
#include <cstdint>

#include "drl/core/pose.hpp"

namespace drl {

enum class Termination : std::uint8_t {
  Converged,              // increment below the translation/rotation epsilons
  ErrorPlateau,           // relative error change below its epsilon
  MaxIterations,          // iteration limit reached (the result may still be good)
  TimeLimit,              // wall-time limit reached
  TooFewCorrespondences,  // not enough matched points to estimate a pose
  Degenerate,             // the normal equations are singular (e.g. a single straight wall)
  InvalidInput            // empty or non-finite input
};

inline const char* toString(Termination t) {
  switch (t) {
    case Termination::Converged:
      return "converged";
    case Termination::ErrorPlateau:
      return "error_plateau";
    case Termination::MaxIterations:
      return "max_iterations";
    case Termination::TimeLimit:
      return "time_limit";
    case Termination::TooFewCorrespondences:
      return "too_few_correspondences";
    case Termination::Degenerate:
      return "degenerate";
    case Termination::InvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

struct RegistrationResult {
  Pose3 pose = Pose3::Identity();  // sensor cloud frame (robot base) in the map frame
  Termination termination = Termination::InvalidInput;
  int iterations = 0;
  std::uint32_t correspondences = 0;  // in the last iteration
  double rmse = 0.0;                  // of the last iteration's correspondences (m)
  /// Information matrix (J^T W J of the final iteration) over (x, y, yaw) for 3 DoF or
  /// (x, y, z, roll, pitch, yaw) for 6 DoF, in the top-left block.
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();

  /// A pose came out (it may still be rejected by validation).
  bool usable() const {
    return termination == Termination::Converged || termination == Termination::ErrorPlateau ||
           termination == Termination::MaxIterations || termination == Termination::TimeLimit;
  }
};

/// The result every registration starts from: the guess as its pose (Identity for a non-finite
/// guess, so that a result never holds a non-finite pose), status InvalidInput until it runs.
inline RegistrationResult initialResult(const Pose3& guess) {
  RegistrationResult result;
  result.pose = isFinite(guess) ? guess : Pose3::Identity();
  return result;
}

/// Whether there is anything to register: points on both sides and a finite guess.
template <class Map, class Source>
bool registrable(const Map& map, const Source& source, const Pose3& guess) {
  return !source.empty() && !map.empty() && isFinite(guess);
}

}  // namespace drl
