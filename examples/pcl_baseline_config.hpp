#pragma once
// The configuration of a PCL registration policy (drl::PclIcpConfig, PclGicpConfig,
// PclNdtConfig) from drl's ICP configuration, so that comparisons run PCL with drl's
// thresholds: correspondence distance, iterations, convergence epsilons, the minimum number of
// correspondences and of information. Used by drl_compare_3d and bench_spatial_update.

#include "drl/registration/icp_3d_config.hpp"

namespace drl::examples {

template <class PclConfig>
PclConfig pclConfigFrom(const Icp3Config& icp) {
  PclConfig c;
  c.max_correspondence_distance = icp.max_correspondence_distance;
  c.max_iterations = icp.max_iterations;
  c.translation_epsilon = icp.translation_epsilon;
  c.rotation_epsilon = icp.rotation_epsilon;
  c.min_correspondences = icp.min_correspondences;
  c.min_information_ratio = icp.min_information_ratio;
  return c;
}

}  // namespace drl::examples
