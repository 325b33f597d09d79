#pragma once
// Parameters of the ICP policies, one template for 2D (Icp2Config, drl/registration/icp_2d.hpp)
// and 3D (Icp3Config, drl/registration/icp_3d.hpp): the same fields, in the same order (YAML
// parameter files map onto them one-to-one, drl/adapters/yaml_config.hpp), with defaults per
// dimension. Plain aggregates: designated initializers work.

#include <cstdint>

#include "drl/registration/robust_kernel.hpp"

namespace drl {

/// The defaults that differ between 2D (laser scans on a grid map) and 3D (depth clouds).
template <int Dim>
struct IcpDefaults {
  static constexpr bool k2D = Dim == 2;
  static constexpr float kMaxCorrespondenceDistance = k2D ? 0.5f : 0.3f;  // m
  static constexpr double kMaxTime = k2D ? 0.05 : 0.1;                    // s
  static constexpr std::uint32_t kMinCorrespondences = k2D ? 10 : 20;
  static constexpr double kMinInformationRatio = k2D ? 1e-6 : 1e-2;
};

template <int Dim>
struct IcpConfig {
  static_assert(Dim == 2 || Dim == 3, "IcpConfig: 2D or 3D");
  /// m; in 3D also bounded by the map search's range.
  float max_correspondence_distance = IcpDefaults<Dim>::kMaxCorrespondenceDistance;
  int max_iterations = 50;
  double translation_epsilon = 1e-5;             // m, increment below which it has converged
  double rotation_epsilon = 1e-5;                // rad
  double relative_error_epsilon = 1e-6;          // relative change of the mean squared error
  double max_time = IcpDefaults<Dim>::kMaxTime;  // s of wall time
  std::uint32_t min_correspondences = IcpDefaults<Dim>::kMinCorrespondences;
  RobustKernel kernel{RobustKernelType::Huber, 0.05};
  /// Smallest / largest eigenvalue of the information below which the result is Degenerate.
  /// 3D: of the normalised point-to-plane information (Icp3); 1e-2 means the weakest motion is
  /// constrained by about 1 % of the normals' weight of the strongest (normals tilted ~6
  /// degrees into it on average). 2D: of the point-to-line information itself (Icp2, 1e-6:
  /// only a single straight wall).
  double min_information_ratio = IcpDefaults<Dim>::kMinInformationRatio;
};

}  // namespace drl
