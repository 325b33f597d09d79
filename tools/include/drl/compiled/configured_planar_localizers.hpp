#pragma once
// The configured 3 DoF localizers (drl/pipeline/configured_planar_localizer.hpp) compiled once
// for the project's front ends (drl_localize, the Python module, the ROS node, the tests):
// explicit instantiation declarations of their heavy members, the update for each input cloud
// type the front ends pass, the map preparation and the factories. tools/src/
// configured_planar_localizers.cpp defines them (the drl_configured library). A file that
// includes this header compiles the class and its small inline members only; the pipeline
// itself (registration, validation, global search, map update) is compiled in that one file.
// Include it before anything that uses the localizers (an explicit instantiation declaration
// must precede the first use). Other cloud types still work: they are instantiated where used.

#include "drl/compiled/row_major_points.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/global/branch_and_bound_2d.hpp"
#include "drl/pipeline/configured_planar_localizer.hpp"

// EXTERN is `extern` for the declarations below and empty for the definitions.
#define DRL_CONFIGURED_PLANAR_UPDATE(EXTERN, Global, CloudType)                                \
  EXTERN template UpdateReport Localizer<ConfiguredPlanarPolicies<Global>>::update<CloudType>( \
      const CloudType&, const Pose3&, double);

#define DRL_CONFIGURED_PLANAR_LOCALIZER(EXTERN, Global)                                       \
  DRL_CONFIGURED_PLANAR_UPDATE(EXTERN, Global, PointCloud)                                    \
  DRL_CONFIGURED_PLANAR_UPDATE(EXTERN, Global, compiled::RowMajorPoints<float>)               \
  DRL_CONFIGURED_PLANAR_UPDATE(EXTERN, Global, compiled::RowMajorPoints<double>)              \
  EXTERN template void Localizer<ConfiguredPlanarPolicies<Global>>::prepareStages();          \
  EXTERN template void Localizer<ConfiguredPlanarPolicies<Global>>::updateMap(UpdateReport&); \
  EXTERN template ConfiguredPlanarLocalizer<Global> makeConfiguredPlanarLocalizer<Global>(    \
      const OccupancyGrid&, const PlanarPipelineConfig&, Global, MapCacheReport*);

#define DRL_CONFIGURED_PLANAR_LOCALIZERS(EXTERN)            \
  DRL_CONFIGURED_PLANAR_LOCALIZER(EXTERN, NoStage)          \
  DRL_CONFIGURED_PLANAR_LOCALIZER(EXTERN, BranchAndBound2D) \
  EXTERN template BranchAndBound2D makePlanarGlobal<BranchAndBound2D>(const PlanarPipelineConfig&);

namespace drl {
DRL_CONFIGURED_PLANAR_LOCALIZERS(extern)
}  // namespace drl
