#pragma once
// An occupancy grid as ROS map_server and nav_msgs/OccupancyGrid hold it. Loading from yaml + pgm
// (drl/adapters/yaml_occupancy_grid.hpp, drl/io/map_image.hpp) follows map_server's semantics:
// p = (255 - value) / 255 (or value / 255 with negate), occupied when p > occupied_thresh,
// free when p < free_thresh, unknown otherwise (trinary), with "scale" and "raw" modes too.
// Image row 0 is the top, grid row 0 the bottom (map_server flips the image). A cell (i, j)
// has its centre at origin * ((i + 0.5) * resolution, (j + 0.5) * resolution), where origin is
// the pose (x, y, yaw) of the lower-left corner of the map.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drl/core/point_cloud.hpp"
#include "drl/core/pose.hpp"

namespace drl {

struct OccupancyGrid {
  static constexpr std::int8_t kFree = 0;
  static constexpr std::int8_t kOccupied = 100;
  static constexpr std::int8_t kUnknown = -1;

  double resolution = 0.05;          // metres per cell
  Pose2 origin = Pose2::Identity();  // lower-left corner of cell (0, 0) in the map frame
  int width = 0;
  int height = 0;
  std::vector<std::int8_t> cells;  // row-major, row 0 at the bottom; values -1, 0..100

  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < width && j < height; }
  std::int8_t at(int i, int j) const {
    return cells[static_cast<std::size_t>(j) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(i)];
  }
  std::int8_t& at(int i, int j) {
    return cells[static_cast<std::size_t>(j) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(i)];
  }
  Eigen::Vector2d cellCenter(int i, int j) const {
    return origin * Eigen::Vector2d((i + 0.5) * resolution, (j + 0.5) * resolution);
  }
  /// Cell containing a map-frame point; false when outside the grid.
  bool cellOf(const Eigen::Vector2d& p, int& i, int& j) const {
    const Eigen::Vector2d local = origin.inverse(Eigen::Isometry) * p;
    const double fi = std::floor(local.x() / resolution);
    const double fj = std::floor(local.y() / resolution);
    if (!(fi >= 0 && fj >= 0 && fi < width && fj < height)) return false;
    i = static_cast<int>(fi);
    j = static_cast<int>(fj);
    return true;
  }
  /// Occupancy at a map-frame point; unknown outside the grid.
  std::int8_t valueAt(const Eigen::Vector2d& p) const {
    int i, j;
    return cellOf(p, i, j) ? at(i, j) : kUnknown;
  }
  bool isFree(const Eigen::Vector2d& p) const { return valueAt(p) == kFree; }
  bool isOccupied(int i, int j, int threshold = kOccupied) const { return at(i, j) >= threshold; }
  std::size_t occupiedCount(int threshold = kOccupied) const {
    std::size_t n = 0;
    for (auto c : cells) n += c >= threshold ? 1u : 0u;
    return n;
  }
};

/// Reference cloud: centres of the occupied cells (value >= threshold), z = 0.
inline PointCloud occupiedCellCenters(const OccupancyGrid& g,
                                      int threshold = OccupancyGrid::kOccupied) {
  PointCloud cloud;
  cloud.points.reserve(g.occupiedCount(threshold));
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      if (g.at(i, j) >= threshold) {
        const Eigen::Vector2d c = g.cellCenter(i, j);
        cloud.points.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()), 0.0f);
      }
    }
  }
  return cloud;
}

}  // namespace drl
