#pragma once
// Parameters of the 2D ICP (drl/registration/icp_2d.hpp).

#include <cstdint>

#include "drl/registration/robust_kernel.hpp"

namespace drl {

struct Icp2Config {
  float max_correspondence_distance = 0.5f;  // m
  int max_iterations = 50;
  double translation_epsilon = 1e-5;     // m, increment below which it has converged
  double rotation_epsilon = 1e-5;        // rad
  double relative_error_epsilon = 1e-6;  // relative change of the mean squared error
  double max_time = 0.05;                // s of wall time
  std::uint32_t min_correspondences = 10;
  RobustKernel kernel{RobustKernelType::Huber, 0.05};
};

}  // namespace drl
