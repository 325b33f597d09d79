#pragma once
// drl::PclIcp: pcl::IterativeClosestPoint (point-to-point, SVD) as a drl registration policy
// through the wrapper of drl/adapters/pcl_registration_wrapper.hpp (see there for prepare/align).
//
// Include it before any other header that includes Eigen (see
// pcl_registration_warnings_begin.hpp on GCC 12's warnings).
// clang-format off
#include "drl/adapters/pcl_registration_warnings_begin.hpp"
#include <pcl/registration/icp.h>
#include "drl/adapters/pcl_registration_warnings_end.hpp"
// clang-format on

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "drl/adapters/pcl_registration_wrapper.hpp"

namespace drl {

/// PclIcp and PclIcpPointToPlane.
struct PclIcpConfig {
  float max_correspondence_distance = 0.3f;  // m
  int max_iterations = 50;
  double translation_epsilon = 1e-5;     // m (PCL takes its square)
  double rotation_epsilon = 1e-5;        // rad (PCL takes its cosine)
  double relative_error_epsilon = 1e-6;  // PCL's Euclidean fitness epsilon (relative MSE)
  std::uint32_t min_correspondences = 20;
  double min_information_ratio = 1e-2;  // as Icp3Config
};

namespace detail {

/// PCL ICP's convergence criteria state as a drl termination.
inline Termination fromIcpState(
    pcl::registration::DefaultConvergenceCriteria<float>::ConvergenceState state) {
  using S = pcl::registration::DefaultConvergenceCriteria<float>::ConvergenceState;
  switch (state) {
    case S::CONVERGENCE_CRITERIA_TRANSFORM:
      return Termination::Converged;
    case S::CONVERGENCE_CRITERIA_ABS_MSE:
    case S::CONVERGENCE_CRITERIA_REL_MSE:
      return Termination::ErrorPlateau;
    case S::CONVERGENCE_CRITERIA_ITERATIONS:
    case S::CONVERGENCE_CRITERIA_FAILURE_AFTER_MAX_ITERATIONS:
      return Termination::MaxIterations;
    case S::CONVERGENCE_CRITERIA_NO_CORRESPONDENCES:
    case S::CONVERGENCE_CRITERIA_NOT_CONVERGED:
      return Termination::TooFewCorrespondences;
  }
  return Termination::TooFewCorrespondences;
}

/// The ICP family on points P (pcl::PointXYZ: point-to-point; pcl::PointNormal with
/// IterativeClosestPointWithNormals: point-to-plane).
template <class PclReg, class P>
struct PclIcpFamilyPolicy {
  using Config = PclIcpConfig;
  using Point = P;
  using Reg = PclExposed<PclReg>;
  static std::size_t minSource(const Config& c) {
    return std::max<std::size_t>(c.min_correspondences, 3);
  }
  static void configure(Reg& reg, const Config& c) {
    reg.setMaxCorrespondenceDistance(c.max_correspondence_distance);
    setIcpStyleStopping(reg, c);
    reg.setEuclideanFitnessEpsilon(c.relative_error_epsilon);
  }
  static int iterations(Reg& reg) { return reg.iterations(); }
  static Termination termination(Reg& reg, const Config&, int) {
    const auto criteria = reg.getConvergeCriteria();
    return criteria ? fromIcpState(criteria->getConvergenceState())
                    : Termination::TooFewCorrespondences;
  }
};

struct PclIcpPolicy
    : PclIcpFamilyPolicy<pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>, pcl::PointXYZ> {
  static constexpr const char* kName = "pcl icp";
  static constexpr bool kNeedsNormals = false;
};

}  // namespace detail

/// pcl::IterativeClosestPoint (point-to-point, SVD).
using PclIcp = PclRegistration<detail::PclIcpPolicy>;

}  // namespace drl
