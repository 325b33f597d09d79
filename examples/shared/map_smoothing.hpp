#pragma once
// The 6 DoF map's MLS smoothing (map.mls_radius, map.mls_polynomial_order), compiled in one
// translation unit (map_smoothing.cpp, the object library drl_map_smoothing) for every
// program and test that needs it: under the sanitizers PCL's MLS implementation is compiled
// into the unit that includes drl/adapters/pcl_mls.hpp, and its non-inline functions may be
// defined in only one unit of a program.

#include <drl/core/point_cloud.hpp>
#include <drl/pipeline/spatial_pipeline_config.hpp>

namespace drl::examples {

/// `map` smoothed by MLS with the map section's radius and polynomial order, with the fitted
/// surface's normals (oriented like the map's where it has normals); points with fewer than
/// 3 neighbours within the radius are dropped. Throws drl::Error on an invalid radius or order.
PointCloud smoothMap(const PointCloud& map, const SpatialMapConfig& config);

}  // namespace drl::examples
