#pragma once
// Parameters of the 3D ICP (drl/registration/icp_3d.hpp).

#include <cstdint>

#include "drl/registration/robust_kernel.hpp"

namespace drl {

struct Icp3Config {
  float max_correspondence_distance = 0.3f;  // m (also bounded by the map search's range)
  int max_iterations = 50;
  double translation_epsilon = 1e-5;     // m, increment below which it has converged
  double rotation_epsilon = 1e-5;        // rad
  double relative_error_epsilon = 1e-6;  // relative change of the mean squared error
  double max_time = 0.1;                 // s of wall time
  std::uint32_t min_correspondences = 20;
  RobustKernel kernel{RobustKernelType::Huber, 0.05};
  /// Smallest / largest eigenvalue of the normalised point-to-plane information below which
  /// the result is Degenerate. 1e-2: the weakest motion is constrained by about 1 % of the
  /// normals' weight of the strongest (normals tilted ~6 degrees into it on average).
  double min_information_ratio = 1e-2;
};

}  // namespace drl
