#pragma once
// The configured 6 DoF localizer (drl/pipeline/configured_spatial_localizer.hpp) compiled once
// for the project's front ends (drl_localize_3d, the Python module, the ROS node, the tests):
// explicit instantiation declarations of its heavy members, the update and the factory for
// each cloud type the front ends pass, the map preparation and the SLAM start.
// tools/src/configured_spatial_localizers.cpp defines them (the drl_configured library); see
// configured_planar_localizers.hpp for the rules.

#include "drl/compiled/row_major_points.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/pipeline/configured_spatial_localizer.hpp"

#define DRL_CONFIGURED_SPATIAL_CLOUD(EXTERN, CloudType)                                 \
  EXTERN template UpdateReport Localizer<ConfiguredSpatialPolicies>::update<CloudType>( \
      const CloudType&, const Pose3&, double);                                          \
  EXTERN template ConfiguredSpatialLocalizer makeConfiguredSpatialLocalizer<CloudType>( \
      const CloudType&, const SpatialPipelineConfig&, MapCacheReport*);

#define DRL_CONFIGURED_SPATIAL_LOCALIZERS(EXTERN)                                      \
  DRL_CONFIGURED_SPATIAL_CLOUD(EXTERN, PointCloud)                                     \
  DRL_CONFIGURED_SPATIAL_CLOUD(EXTERN, compiled::RowMajorPoints<float>)                \
  DRL_CONFIGURED_SPATIAL_CLOUD(EXTERN, compiled::RowMajorPoints<double>)               \
  EXTERN template void Localizer<ConfiguredSpatialPolicies>::prepareStages();          \
  EXTERN template void Localizer<ConfiguredSpatialPolicies>::updateMap(UpdateReport&); \
  EXTERN template ConfiguredSpatialLocalizer startConfiguredSpatialSlam<PointCloud>(   \
      const PointCloud&, const Pose3&, const Pose3&, double, const SpatialPipelineConfig&);

namespace drl {
DRL_CONFIGURED_SPATIAL_LOCALIZERS(extern)
}  // namespace drl
