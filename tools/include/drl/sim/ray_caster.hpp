#pragma once
// Exact 2D ray casting into an occupancy grid (Amanatides & Woo, "A Fast Voxel Traversal
// Algorithm", 1987): the ray visits every cell it passes through, in order, so thin walls are
// never skipped the way fixed-step ray marching skips them.
//
// Hit definition: cells are solid squares. The returned distance is where the ray enters the
// first occupied cell (its boundary), not the cell centre, so an axis-aligned ray from x0 to a
// wall whose first occupied column starts at xw returns exactly xw - x0 (up to rounding). A ray
// passing exactly through a cell corner touches both cells sharing it and counts as a hit.
// A ray starting inside an occupied cell returns 0. Unknown cells (-1) and free cells are
// transparent; the space outside the grid is empty (no return).
//
// No return (nothing occupied within max_range, or the ray leaves the grid) is +infinity,
// which is what ROS laser drivers publish for "no echo" (REP 117).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "drl/core/error.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/core/pose.hpp"

namespace drl::sim {

class RayCaster {
 public:
  /// Cells with value >= occupied_threshold are obstacles (default: only kOccupied = 100, the
  /// cells occupiedCellCenters() uses as the reference cloud).
  explicit RayCaster(const OccupancyGrid& grid, int occupied_threshold = OccupancyGrid::kOccupied)
      : grid_(grid),
        threshold_(occupied_threshold),
        to_grid_(grid.origin.inverse(Eigen::Isometry)) {
    if (!(grid.resolution > 0.0)) throw Error("RayCaster: grid resolution must be positive");
    if (grid.cells.size() !=
        static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(grid.height)) {
      throw Error("RayCaster: grid has " + std::to_string(grid.cells.size()) + " cells for " +
                  std::to_string(grid.width) + " x " + std::to_string(grid.height));
    }
    if (occupied_threshold < 1) throw Error("RayCaster: occupied threshold must be >= 1");
  }

  /// Distance (m) from `origin` (map frame) along the map-frame direction `angle` to the first
  /// occupied cell's boundary, or +inf when no occupied cell starts within max_range.
  double cast(const Eigen::Vector2d& origin, double angle, double max_range) const {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const double res = grid_.resolution;
    // Work in grid-local cell units: cell (i, j) is the square [i, i+1) x [j, j+1).
    const Eigen::Vector2d o = (to_grid_ * origin) / res;
    const Eigen::Vector2d d = to_grid_.linear() * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    const double t_max = max_range / res;
    if (!o.allFinite() || !d.allFinite() || !(t_max >= 0.0)) return kInf;

    // Clip the ray to the grid rectangle so origins outside the map work too.
    double t0 = 0.0, t1 = t_max;
    const double size[2] = {static_cast<double>(grid_.width), static_cast<double>(grid_.height)};
    for (int a = 0; a < 2; ++a) {
      if (d[a] == 0.0) {
        if (o[a] < 0.0 || o[a] >= size[a]) return kInf;
        continue;
      }
      double ta = (0.0 - o[a]) / d[a];
      double tb = (size[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (t0 > t1) return kInf;

    int i = std::clamp(static_cast<int>(std::floor(o.x() + t0 * d.x())), 0, grid_.width - 1);
    int j = std::clamp(static_cast<int>(std::floor(o.y() + t0 * d.y())), 0, grid_.height - 1);
    const int step_i = d.x() > 0.0 ? 1 : -1;
    const int step_j = d.y() > 0.0 ? 1 : -1;
    // Ray parameter of the next vertical / horizontal cell boundary, and the spacing of those.
    const double delta_i = d.x() != 0.0 ? 1.0 / std::abs(d.x()) : kInf;
    const double delta_j = d.y() != 0.0 ? 1.0 / std::abs(d.y()) : kInf;
    double next_i = d.x() != 0.0 ? (i + (step_i > 0 ? 1 : 0) - o.x()) / d.x() : kInf;
    double next_j = d.y() != 0.0 ? (j + (step_j > 0 ? 1 : 0) - o.y()) / d.y() : kInf;

    double t = t0;
    const std::int8_t* cells = grid_.cells.data();
    const std::size_t w = static_cast<std::size_t>(grid_.width);
    while (true) {
      if (cells[static_cast<std::size_t>(j) * w + static_cast<std::size_t>(i)] >= threshold_) {
        return t * res;
      }
      // Ties (exact corner crossings) step in x first, so the cell beside the corner is
      // visited too: a ray grazing a corner hits it.
      if (next_i <= next_j) {
        t = next_i;
        next_i += delta_i;
        i += step_i;
        if (i < 0 || i >= grid_.width) return kInf;
      } else {
        t = next_j;
        next_j += delta_j;
        j += step_j;
        if (j < 0 || j >= grid_.height) return kInf;
      }
      if (t > t_max) return kInf;
    }
  }

  const OccupancyGrid& grid() const { return grid_; }

 private:
  const OccupancyGrid& grid_;
  int threshold_;
  Pose2 to_grid_;  // map frame -> grid-local frame (origin at the lower-left corner, unrotated)
};

/// One-off convenience over RayCaster::cast (see the file comment for the hit definition).
inline double castRay(const OccupancyGrid& grid, const Eigen::Vector2d& origin, double angle,
                      double max_range, int occupied_threshold = OccupancyGrid::kOccupied) {
  return RayCaster(grid, occupied_threshold).cast(origin, angle, max_range);
}

}  // namespace drl::sim
