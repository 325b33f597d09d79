#pragma once
// The 6 DoF localizer a parameter file describes completely at run time: the ready-made
// spatial bundle (drl/pipeline/spatial_localizer.hpp, orientation-search reacquisition) with
// the tracking and recovery objectives (point-to-plane or point-to-point) and the map update
// (`map_update.mode`) chosen from the configuration instead of the type. drl_localize_3d and
// the Python module use it, so both run exactly the same pipeline for the same parameters.

#include <string>

#include "drl/core/cloud_traits.hpp"
#include "drl/core/error.hpp"
#include "drl/mapping/spatial_map_updater.hpp"
#include "drl/pipeline/spatial_localizer.hpp"
#include "drl/pipeline/spatial_pipeline_config.hpp"
#include "drl/pipeline/spatial_slam.hpp"
#include "drl/registration/either_registration.hpp"
#include "drl/registration/icp_3d.hpp"

namespace drl {

/// Point-to-plane or point-to-point 3D ICP, as the configuration's objective says.
using ConfiguredSpatialIcp = EitherRegistration<Icp3<PointToPlane>, Icp3<PointToPoint>>;

struct ConfiguredSpatialPolicies : SpatialPolicies<PointToPlane, PointToPlane, OrientationSearch> {
  using Tracking = ConfiguredSpatialIcp;
  using Recovery = ConfiguredSpatialIcp;
  using MapUpdater = SpatialMapUpdater;  // none, point integration or occupancy, at run time
};

using ConfiguredSpatialLocalizer = Localizer<ConfiguredSpatialPolicies>;

/// map.mls_radius asks for the map to be smoothed before the localizer is made from it (PCL's
/// MLS, seconds for a room; drl_localize_3d does it). Front ends that take the map as it is
/// (the node, the Python module) call this to refuse the key rather than ignore it.
inline void requireNoMapSmoothing(const SpatialPipelineConfig& c, const std::string& who) {
  if (c.map.mls_radius > 0.0)
    throw Error("map.mls_radius: " + who +
                " does not smooth maps; smooth the map once with drl_map_smoothing and give " +
                who + " the result");
}

/// The localizer for map cloud `map_cloud` (any drl cloud type) and parameters `c`; with
/// c.map.cache a path the prepared map is cached there (drl/pipeline/map_cache.hpp).
template <Cloud C>
ConfiguredSpatialLocalizer makeConfiguredSpatialLocalizer(const C& map_cloud,
                                                          const SpatialPipelineConfig& c,
                                                          MapCacheReport* cache_report = nullptr) {
  auto localizer = makeSpatialLocalizer<ConfiguredSpatialLocalizer>(map_cloud, c, cache_report);
  localizer.tracking.useFirst(c.tracking.objective == SpatialObjective::PointToPlane);
  localizer.recovery.useFirst(c.recovery.objective == SpatialObjective::PointToPlane);
  return localizer;
}

/// 6 DoF SLAM with the configured pipeline: startSpatialSlam (drl/pipeline/spatial_slam.hpp)
/// with the objectives the configuration names.
template <Cloud C>
ConfiguredSpatialLocalizer startConfiguredSpatialSlam(const C& first_cloud,
                                                      const Pose3& sensor_in_base,
                                                      const Pose3& start, double stamp,
                                                      const SpatialPipelineConfig& c) {
  auto localizer =
      startSpatialSlam<ConfiguredSpatialLocalizer>(first_cloud, sensor_in_base, start, stamp, c);
  localizer.tracking.useFirst(c.tracking.objective == SpatialObjective::PointToPlane);
  localizer.recovery.useFirst(c.recovery.objective == SpatialObjective::PointToPlane);
  return localizer;
}

}  // namespace drl
