#pragma once
// drl::PclIcpPointToPlane: pcl::IterativeClosestPointWithNormals (point-to-plane, linear least
// squares; needs map normals) as a drl registration policy through the wrapper of
// drl/adapters/pcl_registration_wrapper.hpp. PCL declares it in the same header as the
// point-to-point ICP, so this includes drl/adapters/pcl_icp.hpp (same compile cost) and takes
// its configuration, PclIcpConfig. Include this header before any other header that includes
// Eigen (see pcl_icp.hpp on GCC's warnings).

#include "drl/adapters/pcl_icp.hpp"
// (first: see the note above)

#include <optional>
#include <vector>

#include "drl/registration/fit_evaluation.hpp"

namespace drl {

namespace detail {

struct PclIcpPointToPlanePolicy
    : PclIcpFamilyPolicy<pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal>,
                         pcl::PointNormal> {
  static constexpr const char* kName = "pcl icp point-to-plane";
  static constexpr bool kNeedsNormals = true;

  /// PCL's linear least squares inverts a singular 6x6 system on exactly degenerate geometry
  /// (a single plane): the pose turns NaN and Debian's PCL then aborts on an assertion in the
  /// kd-tree. The degeneracy is the same at any pose, so it is judged at the guess first.
  template <class Search>
  static std::optional<RegistrationResult> precheck(const SpatialMap<Search>& map,
                                                    const std::vector<Eigen::Vector3f>& source,
                                                    const Pose3& guess, const Config& c) {
    const FitEvaluation fit =
        evaluateFit(map, source, guess, c.max_correspondence_distance, c.min_information_ratio);
    if (!(fit.correspondences >= c.min_correspondences && fit.degenerate)) return std::nullopt;
    RegistrationResult r;
    r.pose = guess;
    r.termination = Termination::Degenerate;
    r.correspondences = fit.correspondences;
    r.rmse = fit.rmse;
    r.information = fit.information;
    return r;
  }
};

}  // namespace detail

/// pcl::IterativeClosestPointWithNormals (point-to-plane LLS); needs map normals.
using PclIcpPointToPlane = PclRegistration<detail::PclIcpPointToPlanePolicy>;

}  // namespace drl
