#pragma once
// The ready-made 3 DoF localizer: a map_server grid map, the default planar preprocessing,
// ICP tracking and ICP recovery (objectives chosen at compile time), a lookup-grid map.

#include <algorithm>
#include <string>
#include <type_traits>
#include <utility>

#include "drl/filters/grid_map_normals.hpp"
#include "drl/global/branch_and_bound_2d.hpp"
#include "drl/mapping/occupancy_grid_updater.hpp"
#include "drl/mapping/planar_map_updater.hpp"
#include "drl/mapping/point_integration.hpp"
#include "drl/pipeline/localizer.hpp"
#include "drl/pipeline/map_cache.hpp"
#include "drl/pipeline/planar_pipeline_config.hpp"
#include "drl/pipeline/planar_preprocessor.hpp"
#include "drl/pipeline/policies.hpp"
#include "drl/registration/icp_2d.hpp"
#include "drl/search/lookup_grid.hpp"
#include "drl/search/planar_map.hpp"
#include "drl/validation/grid_map_sanity.hpp"

namespace drl {

/// The policy bundle of the ready-made 3 DoF localizer (drl/pipeline/policies.hpp); derive
/// from it to change one slot, e.g. struct P : PlanarPolicies<> { using Validator = V; }.
template <class TrackingObjective = PointToLine, class RecoveryObjective = PointToPoint,
          class GlobalStage = NoStage, class Search = LookupGrid2>
using PlanarPolicies = StagePolicies<PlanarMap<Search>, PlanarPreprocessor<>,
                                     Icp2<TrackingObjective>, Icp2<RecoveryObjective>, GlobalStage>;

template <class TrackingObjective = PointToLine, class RecoveryObjective = PointToPoint,
          class GlobalStage = NoStage, class Search = LookupGrid2>
using PlanarLocalizer =
    Localizer<PlanarPolicies<TrackingObjective, RecoveryObjective, GlobalStage, Search>>;

/// Builds the search map once for every distance any stage or validator will query. With
/// c.map.cache a path (and the lookup grid as search), the prepared map is loaded from that
/// cache file when it holds this map, and written to it otherwise (drl/pipeline/map_cache.hpp);
/// what happened goes to `cache_report` when given. A grid that fails requireSaneGridMap
/// (c.map.max_occupied_fraction) is refused with drl::Error.
template <class Search = LookupGrid2>
PlanarMap<Search> makePlanarMap(const OccupancyGrid& grid, const PlanarPipelineConfig& c,
                                MapCacheReport* cache_report = nullptr) {
  requireSaneGridMap(grid, c.map.max_occupied_fraction);
  const LocalizerConfig& l = c.localizer;
  const float reach =
      std::max({c.tracking.icp.max_correspondence_distance,
                c.recovery.icp.max_correspondence_distance, l.tracking_validation.inlier_distance,
                l.recovery_validation.inlier_distance, l.global_validation.inlier_distance});
  const auto build = [&] {
    Search search;
    if constexpr (std::is_same_v<Search, LookupGrid2>) search.resolution = c.map.lookup_resolution;
    return PlanarMap<Search>::fromCloud(planarMapFromGrid(grid, c.map.normal_radius), reach,
                                        std::move(search));
  };
  if constexpr (std::is_same_v<Search, LookupGrid2>) {
    const std::string path = mapCacheFile(c.map.cache);
    return cachedMap<PlanarMap<Search>>(
        path, map_cache_detail::kPlanarLookupGridKind,
        path.empty() ? 0
                     : planarMapCacheKey(grid, c.map.normal_radius, c.map.lookup_resolution, reach),
        build, cache_report);
  } else {
    if (cache_report) *cache_report = MapCacheReport{};
    return build();
  }
}

/// The global stage a PlanarPipelineConfig describes, for the stage types drl's core knows;
/// others (e.g. the PCL feature estimator) are default-constructed here and can be passed to
/// makePlanarLocalizer ready-made instead.
template <class Global>
Global makePlanarGlobal(const PlanarPipelineConfig& c) {
  if constexpr (std::is_same_v<Global, BranchAndBound2D>) {
    return BranchAndBound2D(c.global.branch_and_bound);
  } else {
    return Global{};
  }
}

/// The map updater a PlanarPipelineConfig describes for the updater types drl's core knows
/// (PlanarMapUpdater, OccupancyGridUpdater, PointIntegration<2>; the first two keep the grid
/// the map was made from);
/// others are default-constructed and can be assigned to the localizer's map_updater.
template <class Updater>
Updater makePlanarMapUpdater(const OccupancyGrid& grid, const PlanarPipelineConfig& c) {
  if constexpr (std::is_same_v<Updater, PlanarMapUpdater>) {
    return PlanarMapUpdater(grid, c.map_update, c.map.normal_radius);
  } else if constexpr (std::is_same_v<Updater, OccupancyGridUpdater>) {
    return OccupancyGridUpdater(grid, c.map_update.occupancy, c.map.normal_radius);
  } else if constexpr (std::is_same_v<Updater, PointIntegration<2>>) {
    return PointIntegration<2>(c.map_update.pointIntegration());
  } else {
    return Updater{};
  }
}

template <class L>
L makePlanarLocalizer(const OccupancyGrid& grid, const PlanarPipelineConfig& c,
                      typename L::GlobalType global, MapCacheReport* cache_report = nullptr) {
  L localizer(makePlanarMap<typename L::MapType::SearchType>(grid, c, cache_report),
              makePlanarPreprocessor(c.preprocessing.min_range, c.preprocessing.max_range,
                                     c.preprocessing.voxel_size, c.preprocessing.max_points,
                                     c.preprocessing.seed),
              typename L::TrackingType(c.tracking.icp), typename L::RecoveryType(c.recovery.icp),
              std::move(global), c.localizer);
  if constexpr (L::kHasMapUpdate)
    localizer.map_updater = makePlanarMapUpdater<typename L::MapUpdaterType>(grid, c);
  return localizer;
}

template <class L>
L makePlanarLocalizer(const OccupancyGrid& grid, const PlanarPipelineConfig& c) {
  return makePlanarLocalizer<L>(grid, c, makePlanarGlobal<typename L::GlobalType>(c));
}

}  // namespace drl
