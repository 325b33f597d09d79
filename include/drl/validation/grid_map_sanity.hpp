#pragma once
// A grid map checked before drl localizes against it (docs/reliability.md). Against a map whose
// occupancy is inverted (map_server's `negate` or `mode` set wrongly) or occupied everywhere,
// every scan point lies near some occupied cell, so the inlier metrics pass whatever the pose;
// the free-space check rejects such poses at run time, and this check refuses the map at load
// time, with the reason, before any pose is reported.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "drl/core/error.hpp"
#include "drl/core/occupancy_grid.hpp"

namespace drl {

/// Cells of a grid by what the localizer makes of them: occupied (>= kOccupied, the cells the
/// map's points come from), free (kFree) and the rest (unknown, or partly occupied in scale mode).
struct GridMapCensus {
  std::size_t occupied = 0, free = 0, other = 0;
};

inline GridMapCensus censusOf(const OccupancyGrid& grid) {
  GridMapCensus census;
  for (const std::int8_t c : grid.cells) {
    if (c >= OccupancyGrid::kOccupied)
      ++census.occupied;
    else if (c == OccupancyGrid::kFree)
      ++census.free;
    else
      ++census.other;
  }
  return census;
}

/// Throws drl::Error when localization against `grid` cannot be trusted: every cell occupied,
/// or, where the map has free space, occupied cells more than `max_occupied_fraction` of the
/// known (free + occupied) ones. A real building is mostly free space (the Jarvis map: 0.4 % of
/// its known cells occupied; an inverted one: 99.6 %). A map without free cells but with unknown
/// ones (walls drawn from a plan, the first scan of a SLAM run) cannot be judged and passes.
/// `max_occupied_fraction` >= 1 turns the check off. `setting` names the parameter in messages.
inline void requireSaneGridMap(const OccupancyGrid& grid, double max_occupied_fraction,
                               const std::string& setting = "map.max_occupied_fraction") {
  if (max_occupied_fraction >= 1.0) return;
  const GridMapCensus n = censusOf(grid);
  const std::string hint =
      ": localization against it cannot be trusted (an inverted map? check negate and mode in "
      "its yaml; " +
      setting + ": 1 accepts it)";
  if (n.occupied > 0 && n.free == 0 && n.other == 0) {
    throw Error("map: every one of its " + std::to_string(n.occupied) + " cells is occupied" +
                hint);
  }
  if (n.free == 0) return;
  const double fraction =
      static_cast<double>(n.occupied) / static_cast<double>(n.occupied + n.free);
  if (fraction > max_occupied_fraction) {
    char numbers[96];
    std::snprintf(numbers, sizeof numbers, " (%.1f %%) are occupied, more than ", 100.0 * fraction);
    char limit[32];
    std::snprintf(limit, sizeof limit, " = %g", max_occupied_fraction);
    throw Error("map: " + std::to_string(n.occupied) + " of its " +
                std::to_string(n.occupied + n.free) + " known cells" + numbers + setting + limit +
                hint);
  }
}

}  // namespace drl
