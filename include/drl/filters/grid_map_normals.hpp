#pragma once
// Reference cloud with line normals for a 2D occupancy-grid map. The normal of each occupied
// cell comes from PCA (pcaNormal) over the occupied cells within a radius (the eigenvector of the
// smallest eigenvalue), oriented towards free space: the side whose neighbourhood holds more free
// cells. Point-to-line ICP only needs the line, but a consistent orientation lets validation
// reject matches against the back of a wall.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drl/core/occupancy_grid.hpp"
#include "drl/filters/pca_normal.hpp"

namespace drl {

struct PlanarMapCloud {
  std::vector<Eigen::Vector2f> points;
  std::vector<Eigen::Vector2f> normals;  // unit, towards free space; zero where undefined
};

/// Neighbourhood half-size (cells) and squared radius (cells^2) of a normal radius (m).
struct GridNormalWindow {
  int cells = 1;
  double radius_squared = 2.25;
  GridNormalWindow(double normal_radius, double resolution)
      : cells(std::max(1, static_cast<int>(std::ceil(normal_radius / resolution)))),
        radius_squared((cells + 0.5) * (cells + 0.5)) {}
};

/// Line normal (map frame, unit, towards free space; zero where undefined) of occupied cell
/// (i, j). Also used where a map that changes re-estimates the normals around a changed cell
/// (drl/mapping/occupancy_grid_updater.hpp).
template <class Grid>
Eigen::Vector2d gridCellNormal(const Grid& grid, int i, int j, const GridNormalWindow& w,
                               int occupied_threshold = OccupancyGrid::kOccupied) {
  PcaAccumulator<2> acc;  // offsets from the cell, in cells
  Eigen::Vector2d free_dir = Eigen::Vector2d::Zero();
  const int k = w.cells;
  for (int dj = -k; dj <= k; ++dj) {
    for (int di = -k; di <= k; ++di) {
      if (di * di + dj * dj > w.radius_squared || !grid.inside(i + di, j + dj)) continue;
      const std::int8_t v = grid.at(i + di, j + dj);
      const Eigen::Vector2d d(di, dj);
      if (v >= occupied_threshold) {
        acc.add(d);
      } else if (v == OccupancyGrid::kFree) {
        free_dir += d;
      }
    }
  }
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();
  if (acc.count() >= 2) {
    normal = pcaNormal<2>(acc.covariance()).normal;
    // Oriented towards the free side (grid frame), then rotated into the map frame.
    if (normal.dot(free_dir) < 0.0) normal = -normal;
    normal = grid.origin.linear() * normal;
  } else if (free_dir.norm() > 0.0) {
    normal = grid.origin.linear() * free_dir.normalized();  // isolated cell
  }
  return normal;
}

/// `Grid` is an OccupancyGrid or a type with its cell interface (at, inside, cellCenter, origin,
/// resolution, occupiedCount). A template also so that the per-cell eigen-decomposition is
/// compiled only where a map is prepared, not in every file including the planar localizer.
template <class Grid>
PlanarMapCloud planarMapFromGrid(const Grid& grid, double normal_radius = 0.05,
                                 int occupied_threshold = OccupancyGrid::kOccupied) {
  PlanarMapCloud out;
  const GridNormalWindow window(normal_radius, grid.resolution);
  out.points.reserve(grid.occupiedCount(occupied_threshold));
  for (int j = 0; j < grid.height; ++j) {
    for (int i = 0; i < grid.width; ++i) {
      if (grid.at(i, j) < occupied_threshold) continue;
      const Eigen::Vector2d normal = gridCellNormal(grid, i, j, window, occupied_threshold);
      const Eigen::Vector2d c = grid.cellCenter(i, j);
      out.points.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
      out.normals.push_back(normal.cast<float>());
    }
  }
  return out;
}

}  // namespace drl
