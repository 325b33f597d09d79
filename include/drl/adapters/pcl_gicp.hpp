#pragma once
// drl::PclGicp: pcl::GeneralizedIterativeClosestPoint (Segal et al. 2009) as a drl registration
// policy through the wrapper of drl/adapters/pcl_registration_wrapper.hpp; the target
// covariances are computed in prepare() (PCL only computes them lazily inside the first align).
//
// Include it before any other header that includes Eigen (see
// pcl_registration_warnings_begin.hpp on GCC 12's warnings).
// clang-format off
#include "drl/adapters/pcl_registration_warnings_begin.hpp"
#include <pcl/registration/gicp.h>
#include "drl/adapters/pcl_registration_warnings_end.hpp"
// clang-format on

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "drl/adapters/pcl_registration_wrapper.hpp"

namespace drl {

struct PclGicpConfig {
  float max_correspondence_distance = 0.3f;  // m
  int max_iterations = 50;
  double translation_epsilon = 1e-5;  // m, per element of the transform increment
  double rotation_epsilon = 1e-5;     // per element of the rotation-matrix increment
  int k_neighbours = 20;              // PCL's correspondence randomness (Segal's k)
  int max_inner_iterations = 20;      // BFGS iterations per association
  std::uint32_t min_correspondences = 20;
  double min_information_ratio = 1e-2;
};

namespace detail {

/// GICP with its target covariances computable up front.
struct PclGicpExposed : pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> {
  int iterations() const { return nr_iterations_; }
  void precomputeTargetCovariances() {
    target_covariances_ = std::make_shared<MatricesVector>();
    computeCovariances<pcl::PointXYZ>(target_, tree_, *target_covariances_);
  }
};

/// PCL's GICP reports converged both on a small increment and on the iteration limit.
struct PclGicpPolicy : TerminationFromConvergedFlag {
  using Config = PclGicpConfig;
  using Point = pcl::PointXYZ;
  using Reg = PclGicpExposed;
  static constexpr const char* kName = "pcl gicp";
  static constexpr bool kNeedsNormals = false;
  static void beforeTarget(Reg& reg, const Config& c) {
    reg.setCorrespondenceRandomness(c.k_neighbours);
  }
  static void afterTarget(Reg& reg) { reg.precomputeTargetCovariances(); }
  /// PCL needs k neighbours for every source covariance.
  static std::size_t minSource(const Config& c) {
    return std::max<std::size_t>(
        {c.min_correspondences, static_cast<std::size_t>(c.k_neighbours), 4});
  }
  static void configure(Reg& reg, const Config& c) {
    reg.setMaxCorrespondenceDistance(c.max_correspondence_distance);
    reg.setMaximumIterations(c.max_iterations);
    reg.setMaximumOptimizerIterations(c.max_inner_iterations);
    reg.setTransformationEpsilon(c.translation_epsilon);
    reg.setRotationEpsilon(c.rotation_epsilon);
  }
  static int iterations(Reg& reg) { return reg.iterations(); }
};

}  // namespace detail

/// pcl::GeneralizedIterativeClosestPoint; target covariances computed in prepare().
using PclGicp = PclRegistration<detail::PclGicpPolicy>;

}  // namespace drl
