#pragma once
// The 3 DoF localizer a parameter file describes completely at run time: the ready-made
// planar bundle (drl/pipeline/planar_localizer.hpp) with the tracking and recovery objectives
// (point-to-line or point-to-point, `tracking.objective`, `recovery.objective`) and the map
// update (`map_update.mode`) chosen from the configuration instead of the type. drl_localize and
// the Python module use it, so both run exactly the same pipeline for the same parameters.
// Only the global stage stays a type (NoStage or BranchAndBound2D; the PCL feature stage in
// drl_localize), since each one brings its own precomputation.

#include <utility>

#include "drl/core/occupancy_grid.hpp"
#include "drl/mapping/planar_map_updater.hpp"
#include "drl/pipeline/planar_localizer.hpp"
#include "drl/pipeline/planar_pipeline_config.hpp"
#include "drl/registration/either_registration.hpp"
#include "drl/registration/icp_2d.hpp"

namespace drl {

/// Point-to-line or point-to-point ICP, as the configuration's objective says.
using ConfiguredPlanarIcp = EitherRegistration<Icp2<PointToLine>, Icp2<PointToPoint>>;

template <class Global = NoStage>
struct ConfiguredPlanarPolicies : PlanarPolicies<PointToLine, PointToPoint, Global> {
  using Tracking = ConfiguredPlanarIcp;
  using Recovery = ConfiguredPlanarIcp;
  using MapUpdater = PlanarMapUpdater;  // none, point integration or occupancy, at run time
};

template <class Global = NoStage>
using ConfiguredPlanarLocalizer = Localizer<ConfiguredPlanarPolicies<Global>>;

/// The localizer for map `grid` and parameters `c`, with global stage `global` moved in.
template <class Global>
ConfiguredPlanarLocalizer<Global> makeConfiguredPlanarLocalizer(const OccupancyGrid& grid,
                                                                const PlanarPipelineConfig& c,
                                                                Global global) {
  auto localizer =
      makePlanarLocalizer<ConfiguredPlanarLocalizer<Global>>(grid, c, std::move(global));
  localizer.tracking.useFirst(c.tracking.objective == PlanarObjective::PointToLine);
  localizer.recovery.useFirst(c.recovery.objective == PlanarObjective::PointToLine);
  return localizer;
}

/// The same with the global stage built from `c` (makePlanarGlobal).
template <class Global = NoStage>
ConfiguredPlanarLocalizer<Global> makeConfiguredPlanarLocalizer(const OccupancyGrid& grid,
                                                                const PlanarPipelineConfig& c) {
  return makeConfiguredPlanarLocalizer<Global>(grid, c, makePlanarGlobal<Global>(c));
}

}  // namespace drl
