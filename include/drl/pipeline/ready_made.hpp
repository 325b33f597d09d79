#pragma once
// The ready-made localizers, compiled once per program instead of in every file that uses
// them. Including this header declares their explicit instantiations (`extern template`): a
// file that builds one and calls update() with a drl::PointCloud compiles only its own code,
// not the registrations, the map preparation and the global search behind them. Exactly one
// translation unit of the program defines them:
//
//   // ready_made_localizers.cpp, compiled once
//   #define DRL_READY_MADE_INSTANTIATE
//   #include <drl/pipeline/ready_made.hpp>
//
// A program that includes this header and has no such file fails to link, naming the member.
// The library stays header-only: the instantiation unit is the user's (or the test suite's)
// own file, not a compiled drl library.

#include <Eigen/Core>

#include "drl/core/occupancy_grid.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/global/branch_and_bound_2d.hpp"
#include "drl/pipeline/planar_localizer.hpp"
#include "drl/pipeline/planar_pipeline_config.hpp"
#include "drl/pipeline/spatial_localizer.hpp"
#include "drl/pipeline/spatial_pipeline_config.hpp"
#include "drl/pipeline/update_report.hpp"

namespace drl {

/// 3 DoF tracking and recovery (ICP point-to-line, then point-to-point) on a lookup grid.
using ReadyPlanarLocalizer = PlanarLocalizer<>;
/// The same with branch-and-bound global localization (paper section 2.3) when lost.
using ReadyPlanarGlobalLocalizer = PlanarLocalizer<PointToLine, PointToPoint, BranchAndBound2D>;
/// 6 DoF tracking and recovery (ICP point-to-plane) on a voxel hash.
using ReadySpatialLocalizer = SpatialLocalizer<>;

}  // namespace drl

#ifdef DRL_READY_MADE_INSTANTIATE
#define DRL_READY_MADE_TEMPLATE template
#else
#define DRL_READY_MADE_TEMPLATE extern template
#endif

// The localizers' members defined outside their class (update, the stages, the map
// preparation) and the map builders the factories call.
DRL_READY_MADE_TEMPLATE class drl::Localizer<drl::ReadyPlanarLocalizer::PoliciesType>;
DRL_READY_MADE_TEMPLATE class drl::Localizer<drl::ReadyPlanarGlobalLocalizer::PoliciesType>;
DRL_READY_MADE_TEMPLATE class drl::Localizer<drl::ReadySpatialLocalizer::PoliciesType>;
DRL_READY_MADE_TEMPLATE drl::UpdateReport drl::ReadyPlanarLocalizer::update<drl::PointCloud>(
    const drl::PointCloud&, const drl::Pose3&, double);
DRL_READY_MADE_TEMPLATE drl::UpdateReport drl::ReadyPlanarGlobalLocalizer::update<drl::PointCloud>(
    const drl::PointCloud&, const drl::Pose3&, double);
DRL_READY_MADE_TEMPLATE drl::UpdateReport drl::ReadySpatialLocalizer::update<drl::PointCloud>(
    const drl::PointCloud&, const drl::Pose3&, double);
DRL_READY_MADE_TEMPLATE drl::PlanarMap<drl::LookupGrid2> drl::makePlanarMap<drl::LookupGrid2>(
    const drl::OccupancyGrid&, const drl::PlanarPipelineConfig&, drl::MapCacheReport*);
DRL_READY_MADE_TEMPLATE drl::SpatialMap<drl::VoxelHash3>
drl::makeSpatialMap<drl::VoxelHash3, drl::PointCloud>(const drl::PointCloud&,
                                                      const drl::SpatialPipelineConfig&,
                                                      const Eigen::Vector3d&, drl::MapCacheReport*);

#undef DRL_READY_MADE_TEMPLATE
