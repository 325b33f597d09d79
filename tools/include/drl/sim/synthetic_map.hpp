#pragma once
// A built-in test map, generated in code so the simulator and its tests need no data files:
// a 12 x 8 m room (interior [0, 12] x [0, 8] in the map frame, 0.15 m thick walls, unknown
// space outside them as in a map_server map of a building) with a few obstacles placed so the
// room has no symmetry a localizer could confuse:
//   * a 1.2 x 0.7 m box in the lower-left corner,
//   * a round pillar (r 0.2 m) on the left and a square pillar (0.3 m) near the top wall,
//   * an L-shaped wall on the right (3 m leg along y, 1.2 m foot along x),
//   * a 0.8 x 0.5 m box rotated by 30 deg near the bottom wall,
//   * the top-right corner cut by a 45 deg wall.
// All of them keep out of [2.5, 9.5] x [1.5, 6.5], so the default paths around the room centre
// (6, 4) -- circle R 2, figure-eight R 1.5, waypoint loop R 2 -- keep 0.5 m of clearance.
// A cell is occupied when its centre lies inside a wall or an obstacle.

#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "drl/core/error.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/core/pose.hpp"
#include "drl/io/map_server_writer.hpp"

namespace drl::sim {

struct SyntheticRoom {
  static constexpr double kWidth = 12.0;          // interior, m
  static constexpr double kHeight = 8.0;          // interior, m
  static constexpr double kWallThickness = 0.15;  // m
  static constexpr double kMargin = 0.5;          // unknown border around the walls, m
  /// Centre of the default paths.
  static Eigen::Vector2d center() { return Eigen::Vector2d(6.0, 4.0); }
};

namespace detail {
inline bool inBox(const Eigen::Vector2d& p, double x0, double y0, double x1, double y1) {
  return p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1;
}
// Box of size (w, h) centred at c, rotated by yaw.
inline bool inRotatedBox(const Eigen::Vector2d& p, const Eigen::Vector2d& c, double w, double h,
                         double yaw) {
  const Eigen::Vector2d q = Eigen::Rotation2Dd(-yaw) * (p - c);
  return std::abs(q.x()) <= 0.5 * w && std::abs(q.y()) <= 0.5 * h;
}
}  // namespace detail

/// True when a map-frame point is inside an obstacle of the synthetic room (walls excluded).
inline bool syntheticRoomObstacle(const Eigen::Vector2d& p) {
  using detail::inBox;
  if (inBox(p, 0.6, 0.6, 1.8, 1.3)) return true;                   // box, lower left
  if ((p - Eigen::Vector2d(1.2, 5.0)).norm() <= 0.2) return true;  // round pillar
  if (inBox(p, 4.4, 7.0, 4.7, 7.3)) return true;                   // square pillar
  if (inBox(p, 10.3, 3.0, 10.45, 6.0)) return true;                // L wall, long leg
  if (inBox(p, 10.3, 3.0, 11.5, 3.15)) return true;                // L wall, foot
  if (detail::inRotatedBox(p, Eigen::Vector2d(7.5, 0.75), 0.8, 0.5, radians(30.0))) return true;
  if (p.x() + p.y() >= 19.0) return true;  // cut top-right corner
  return false;
}

/// The synthetic room as an occupancy grid with the given cell size (0.02 - 0.1 m sensible).
inline OccupancyGrid makeSyntheticRoom(double resolution = 0.05) {
  if (!(resolution >= 0.005 && resolution <= 0.5)) {
    throw Error("synthetic map: resolution must be within [0.005, 0.5] m");
  }
  constexpr double W = SyntheticRoom::kWidth, H = SyntheticRoom::kHeight;
  constexpr double T = SyntheticRoom::kWallThickness, M = SyntheticRoom::kMargin;
  OccupancyGrid g;
  g.resolution = resolution;
  g.origin = makePose2(-M, -M, 0.0);
  g.width = static_cast<int>(std::ceil((W + 2.0 * M) / resolution - 1e-9));
  g.height = static_cast<int>(std::ceil((H + 2.0 * M) / resolution - 1e-9));
  g.cells.assign(static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height),
                 OccupancyGrid::kUnknown);
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const Eigen::Vector2d c = g.cellCenter(i, j);
      const bool interior = detail::inBox(c, 0.0, 0.0, W, H);
      const bool wall = !interior && detail::inBox(c, -T, -T, W + T, H + T);
      if (wall || (interior && syntheticRoomObstacle(c))) {
        g.at(i, j) = OccupancyGrid::kOccupied;
      } else if (interior) {
        g.at(i, j) = OccupancyGrid::kFree;
      }
    }
  }
  return g;
}

}  // namespace drl::sim
