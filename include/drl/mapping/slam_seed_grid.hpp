#pragma once
// The map a 3 DoF SLAM run starts from (DRL's SLAM mode, paper section 2.6: with no map, the
// first cloud becomes the map, and every accepted cloud after it is integrated): the cells of
// the first scan's returns, placed at the start pose, occupied, everything else unknown, in a
// grid that covers them and the robot. The occupancy updater with MapUpdateConfig's
// occupancy.grow then clears the free space the rays cross and extends the grid as the robot
// explores (drl/mapping/occupancy_grid_updater.hpp); drl_localize --slam runs exactly this.
// With a start pose from the user (drl_localize --initial-pose) the built map is anchored in
// that frame, so it can be compared directly with a known map and its ground truth.

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <string>

#include "drl/core/error.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/core/pose.hpp"

namespace drl {

/// `cloud`: the first scan in the base frame (as the Localizer is given it); `start`: the
/// base's pose in the map; returns beyond `max_range` are left out. Throws drl::Error when
/// fewer than `min_points` returns remain or the resolution is not positive.
inline OccupancyGrid slamSeedGrid(std::span<const Eigen::Vector3f> cloud, const Pose2& start,
                                  double resolution,
                                  double max_range = std::numeric_limits<double>::infinity(),
                                  double margin = 1.0, std::size_t min_points = 20) {
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    throw Error("slam: the map resolution must be > 0");
  Eigen::Vector2d lo = start.translation(), hi = start.translation();
  std::size_t n = 0;
  for (const Eigen::Vector3f& p : cloud) {
    const Eigen::Vector2d b = p.head<2>().cast<double>();
    if (!b.allFinite() || !(b.norm() <= max_range)) continue;
    const Eigen::Vector2d m = start * b;
    lo = lo.cwiseMin(m);
    hi = hi.cwiseMax(m);
    ++n;
  }
  if (n < min_points)
    throw Error("slam: the first scan has " + std::to_string(n) + " valid returns (need " +
                std::to_string(min_points) + ") to start a map from");
  OccupancyGrid g;
  g.resolution = resolution;
  // Whole cells from a multiple of the resolution, so cells of runs from the same start line up.
  const Eigen::Vector2d corner = ((lo.array() - margin) / resolution).floor() * resolution;
  g.origin = makePose2(corner.x(), corner.y(), 0.0);
  const Eigen::Vector2d size = ((hi.array() + margin - corner.array()) / resolution).ceil();
  if (size.prod() > 4.0e8) throw Error("slam: the first scan spans more than 400 M cells");
  g.width = static_cast<int>(size.x());
  g.height = static_cast<int>(size.y());
  g.cells.assign(static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height),
                 OccupancyGrid::kUnknown);
  for (const Eigen::Vector3f& p : cloud) {
    const Eigen::Vector2d b = p.head<2>().cast<double>();
    if (!b.allFinite() || !(b.norm() <= max_range)) continue;
    int i, j;
    if (g.cellOf(start * b, i, j)) g.at(i, j) = OccupancyGrid::kOccupied;
  }
  return g;
}

}  // namespace drl
