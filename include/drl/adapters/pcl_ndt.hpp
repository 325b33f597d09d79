#pragma once
// drl::PclNdt: pcl::NormalDistributionsTransform (Magnusson 2009) as a drl registration policy
// through the wrapper of drl/adapters/pcl_registration_wrapper.hpp; the voxel grid of Gaussians
// is built in prepare(). NDT's voxel grids live in libpcl_filters, which drl::pcl does not link:
// unless the program links it (and defines DRL_PCL_FILTERS_LINKED), PCL's template
// implementation is compiled into the including translation unit (only templates: safe in
// several translation units).
//
// Include it before any other header that includes Eigen (see
// pcl_registration_warnings_begin.hpp on GCC 12's warnings).
// clang-format off
#include "drl/adapters/pcl_registration_warnings_begin.hpp"
#include <pcl/registration/ndt.h>
#ifndef DRL_PCL_FILTERS_LINKED
#include <pcl/filters/impl/voxel_grid.hpp>
#include <pcl/filters/impl/voxel_grid_covariance.hpp>
#endif
#include "drl/adapters/pcl_registration_warnings_end.hpp"
// clang-format on

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "drl/adapters/pcl_registration_wrapper.hpp"

namespace drl {

struct PclNdtConfig {
  float resolution = 0.2f;  // m, voxel size (used by prepare)
  std::uint32_t min_points_per_cell = 6;
  double outlier_ratio = 0.55;
  double step_size = 0.1;  // More-Thuente line search maximum step (m)
  int max_iterations = 50;
  double translation_epsilon = 1e-5;  // m (PCL takes its square)
  double rotation_epsilon = 1e-5;     // rad (PCL takes its cosine)
  /// For the reported correspondences / rmse / information (drl's map search).
  float max_correspondence_distance = 0.3f;
  std::uint32_t min_correspondences = 20;
  double min_information_ratio = 1e-2;
};

namespace detail {

/// PCL's NDT also reports converged on the iteration limit.
struct PclNdtPolicy : TerminationFromConvergedFlag {
  using Config = PclNdtConfig;
  using Point = pcl::PointXYZ;
  using Reg = pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ>;
  static constexpr const char* kName = "pcl ndt";
  static constexpr bool kNeedsNormals = false;
  /// NDT's setInputTarget builds the voxel grid; the kd-tree PCL's base class would otherwise
  /// build over the full target on the first align is handed over built.
  static void beforeTarget(Reg& reg, const Config& c) {
    reg.setResolution(c.resolution);
    reg.setMinPointPerVoxel(static_cast<int>(c.min_points_per_cell));
    reg.setOulierRatio(c.outlier_ratio);  // sic: PCL 1.13 spelling
  }
  static std::size_t minSource(const Config& c) {
    return std::max<std::size_t>(c.min_correspondences, 1);
  }
  static void configure(Reg& reg, const Config& c) {
    reg.setStepSize(c.step_size);
    setIcpStyleStopping(reg, c);
  }
  static int iterations(Reg& reg) { return reg.getFinalNumIteration(); }
};

}  // namespace detail

/// pcl::NormalDistributionsTransform; the voxel grid of Gaussians is built in prepare().
using PclNdt = PclRegistration<detail::PclNdtPolicy>;

}  // namespace drl
