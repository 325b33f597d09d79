#pragma once
// The ready-made 3 DoF localizer: a map_server grid map, the default planar preprocessing,
// ICP tracking and ICP recovery (objectives chosen at compile time), a lookup-grid map.

#include <algorithm>

#include "drl/config/planar_config.hpp"
#include "drl/filters/grid_map_normals.hpp"
#include "drl/pipeline/localizer.hpp"
#include "drl/pipeline/planar_preprocessor.hpp"
#include "drl/search/lookup_grid.hpp"
#include "drl/search/planar_map.hpp"

namespace drl {

template <class TrackingObjective = PointToLine, class RecoveryObjective = PointToPoint,
          class Global = NoStage, class Search = LookupGrid2>
using PlanarLocalizer = Localizer<PlanarMap<Search>, PlanarPreprocessor<>, Icp2<TrackingObjective>,
                                  Icp2<RecoveryObjective>, Global>;

/// Builds the search map once for every distance any stage or validator will query.
template <class Search = LookupGrid2>
PlanarMap<Search> makePlanarMap(const OccupancyGrid& grid, const PlanarPipelineConfig& c) {
  const LocalizerConfig& l = c.localizer;
  const float reach = std::max({c.tracking.icp.max_correspondence_distance,
                                c.recovery.icp.max_correspondence_distance,
                                l.tracking_validation.inlier_distance, l.recovery_validation.inlier_distance,
                                l.global_validation.inlier_distance});
  Search search;
  if constexpr (std::is_same_v<Search, LookupGrid2>) search.resolution = c.map.lookup_resolution;
  return PlanarMap<Search>::fromCloud(planarMapFromGrid(grid, c.map.normal_radius), reach, std::move(search));
}

template <class L>
L makePlanarLocalizer(const OccupancyGrid& grid, const PlanarPipelineConfig& c) {
  L loc(makePlanarMap<typename L::MapType::SearchType>(grid, c),
        makePlanarPreprocessor(c.preprocessing.min_range, c.preprocessing.max_range, c.preprocessing.voxel_size,
                               c.preprocessing.max_points, c.preprocessing.seed),
        typename L::TrackingType(c.tracking.icp), typename L::RecoveryType(c.recovery.icp), c.localizer);
  return loc;
}

}  // namespace drl
