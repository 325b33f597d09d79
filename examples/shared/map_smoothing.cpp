// The one translation unit that compiles PCL's MLS for the programs and tests
// (map_smoothing.hpp says why).
#include "map_smoothing.hpp"

#include <drl/adapters/pcl_mls.hpp>

namespace drl::examples {

PointCloud smoothMap(const PointCloud& map, const SpatialMapConfig& config) {
  return smoothMls(map, MlsOptions{.search_radius = config.mls_radius,
                                   .polynomial_order = config.mls_polynomial_order,
                                   .compute_normals = true});
}

}  // namespace drl::examples
