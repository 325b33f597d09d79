#pragma once
// The 3 DoF localizer a parameter file describes completely at run time: the ready-made
// planar bundle (drl/pipeline/planar_localizer.hpp) with the tracking and recovery objectives
// (point-to-line or point-to-point, `tracking.objective`, `recovery.objective`) and the map
// update (`map_update.mode`) chosen from the configuration instead of the type. drl_localize and
// the Python module use it, so both run exactly the same pipeline for the same parameters.
// Only the global stage stays a type (NoStage or BranchAndBound2D; the PCL feature stage in
// drl_localize), since each one brings its own precomputation; RuntimePlanarLocalizer picks
// one of the first two from the parameters too.

#include <memory>
#include <utility>
#include <variant>

#include "drl/core/error.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/global/branch_and_bound_2d.hpp"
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
ConfiguredPlanarLocalizer<Global> makeConfiguredPlanarLocalizer(
    const OccupancyGrid& grid, const PlanarPipelineConfig& c, Global global,
    MapCacheReport* cache_report = nullptr) {
  auto localizer = makePlanarLocalizer<ConfiguredPlanarLocalizer<Global>>(
      grid, c, std::move(global), cache_report);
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

/// The configured localizer with the global stage chosen at run time as well
/// (`global.method`: `branch_and_bound` or `none`), for callers that take every parameter
/// from a file: the Python module and the ROS node. Each update runs one of the two types
/// through one switch; `features` needs the PCL feature stage (drl_localize) and is refused.
class RuntimePlanarLocalizer {
 public:
  using WithoutGlobal = ConfiguredPlanarLocalizer<NoStage>;
  using WithBranchAndBound = ConfiguredPlanarLocalizer<BranchAndBound2D>;

  /// With c.map.cache a path the prepared map is cached there; `cache_report` gets the outcome.
  RuntimePlanarLocalizer(const OccupancyGrid& grid, const PlanarPipelineConfig& c,
                         MapCacheReport* cache_report = nullptr) {
    switch (c.global.method) {
      case PlanarGlobalMethod::None:
        localizer_ = std::make_unique<WithoutGlobal>(
            makeConfiguredPlanarLocalizer<NoStage>(grid, c, NoStage{}, cache_report));
        return;
      case PlanarGlobalMethod::BranchAndBound:
        localizer_ =
            std::make_unique<WithBranchAndBound>(makeConfiguredPlanarLocalizer<BranchAndBound2D>(
                grid, c, makePlanarGlobal<BranchAndBound2D>(c), cache_report));
        return;
      case PlanarGlobalMethod::Features:
        break;
    }
    throw Error(
        "global.method 'features' (PCL descriptors) is only available in drl_localize; use "
        "'branch_and_bound' or 'none'");
  }

  /// fn(localizer) with the localizer's actual type.
  template <class Fn>
  decltype(auto) visit(Fn&& fn) {
    return std::visit([&](auto& l) -> decltype(auto) { return fn(*l); }, localizer_);
  }
  template <class Fn>
  decltype(auto) visit(Fn&& fn) const {
    return std::visit([&](const auto& l) -> decltype(auto) { return fn(std::as_const(*l)); },
                      localizer_);
  }

 private:
  std::variant<std::unique_ptr<WithoutGlobal>, std::unique_ptr<WithBranchAndBound>> localizer_;
};

}  // namespace drl
