#pragma once
// The misses of one ray in an occupancy update (paper section 2.6, OctoMap's sensor model),
// shared by the 3 DoF grid and the 6 DoF voxel updaters. A ray that only grazes static geometry
// (a beam along a pillar's face crosses the face's cells, whose other half holds the face) must
// not erode it: occupied cells are missed only where the ray crosses at most two of them in a
// row. One crossing a line of cells (a removed wall, seen through) passes one or two, one
// running along it passes many.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "drl/mapping/ray_traversal.hpp"

namespace drl::detail {

enum class RayCell { Outside, Occupied, Other };

/// Walks the cells from `start` to `stop` (cell units, see traverseRay): classify(cell) says
/// whether a cell is outside the map (skipped: it neither ends nor extends a run), occupied or
/// not; miss(cell) scores cells that are not occupied, miss_occupied(cell) occupied cells in
/// runs of at most two. `run` is the caller's buffer (no allocation per ray once it has grown).
template <int Dim, class Classify, class Miss, class MissOccupied>
void scoreRayMisses(const Eigen::Matrix<double, Dim, 1>& start,
                    const Eigen::Matrix<double, Dim, 1>& stop,
                    std::vector<Eigen::Matrix<std::int32_t, Dim, 1>>& run, Classify classify,
                    Miss miss, MissOccupied miss_occupied) {
  using Cell = Eigen::Matrix<std::int32_t, Dim, 1>;
  run.clear();
  auto end_run = [&] {
    if (run.size() <= 2)
      for (const Cell& c : run) miss_occupied(c);
    run.clear();
  };
  traverseRay<Dim>(start, stop, [&](const Cell& c) {
    switch (classify(c)) {
      case RayCell::Outside:
        break;
      case RayCell::Occupied:
        run.push_back(c);
        break;
      case RayCell::Other:
        end_run();
        miss(c);
        break;
    }
    return true;
  });
  end_run();
}

}  // namespace drl::detail
