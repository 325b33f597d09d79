#pragma once
// A small analytic 2D world for registration tests: wall segments, rasterised into an
// occupancy grid (the map) and ray-cast exactly (the scans).

#include <cmath>
#include <drl/core/occupancy_grid.hpp>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace drl::test {

struct Segment {
  Eigen::Vector2d a, b;
};

/// A 10 x 6 m room with a box, a pillar and an L-shaped wall (not symmetric).
inline std::vector<Segment> roomSegments() {
  std::vector<Segment> s;
  auto poly = [&](std::vector<Eigen::Vector2d> p, bool closed) {
    for (std::size_t i = 0; i + 1 < p.size(); ++i) s.push_back({p[i], p[i + 1]});
    if (closed) s.push_back({p.back(), p.front()});
  };
  poly({{0, 0}, {10, 0}, {10, 6}, {0, 6}}, true);
  poly({{2, 1}, {3, 1}, {3, 1.6}, {2, 1.6}}, true);      // box
  poly({{7, 4}, {7.4, 4}, {7.4, 4.4}, {7, 4.4}}, true);  // pillar
  poly({{5, 6}, {5, 4.5}, {6.5, 4.5}}, false);           // L-shaped wall
  return s;
}

inline OccupancyGrid rasterize(const std::vector<Segment>& segs, double res = 0.01, double w = 10.5,
                               double h = 6.5) {
  OccupancyGrid g;
  g.resolution = res;
  // Offset by half a cell so that walls at whole metres fall on cell centres, not edges.
  g.origin = makePose2(-0.25 - res / 2, -0.25 - res / 2, 0.0);
  g.width = static_cast<int>(w / res);
  g.height = static_cast<int>(h / res);
  g.cells.assign(static_cast<std::size_t>(g.width) * g.height, OccupancyGrid::kFree);
  for (const auto& s : segs) {
    const double len = (s.b - s.a).norm();
    const int steps = static_cast<int>(len / (res * 0.25)) + 1;
    for (int k = 0; k <= steps; ++k) {
      const Eigen::Vector2d p = s.a + (s.b - s.a) * (static_cast<double>(k) / steps);
      int i, j;
      if (g.cellOf(p, i, j)) g.at(i, j) = OccupancyGrid::kOccupied;
    }
  }
  return g;
}

/// Distance along a ray to the nearest segment (infinity when none).
inline double castRay(const std::vector<Segment>& segs, const Eigen::Vector2d& o,
                      const Eigen::Vector2d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s : segs) {
    const Eigen::Vector2d e = s.b - s.a;
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d w = s.a - o;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;
    const double u = (w.x() * d.y() - w.y() * d.x()) / den;
    if (t > 1e-9 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
  }
  return best;
}

/// A 360 degree scan (points in the robot frame) from `pose`, with Gaussian range noise.
inline std::vector<Eigen::Vector3f> scanFrom(const std::vector<Segment>& segs, const Pose2& pose,
                                             int beams = 720, double noise = 0.0,
                                             unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise > 0 ? noise : 1.0);
  std::vector<Eigen::Vector3f> out;
  for (int i = 0; i < beams; ++i) {
    const double a = 2.0 * std::numbers::pi * i / beams;
    const Eigen::Vector2d d = pose.linear() * Eigen::Vector2d(std::cos(a), std::sin(a));
    double r = castRay(segs, pose.translation(), d);
    if (!std::isfinite(r) || r > 30.0) continue;
    if (noise > 0) r += n(rng);
    out.emplace_back(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)),
                     0.0f);
  }
  return out;
}

/// The room of roomSegments() and its 1 cm grid, built once per test process.
struct RoomWorld {
  std::vector<Segment> segs = roomSegments();
  OccupancyGrid grid = rasterize(segs);
};

inline const RoomWorld& roomWorld() {
  static const RoomWorld w;
  return w;
}

/// A gentle arc through the room at time t: 0.41 m/s, 2.9 deg/s.
inline Pose2 arcPose(double t) { return makePose2(3.5 + 0.4 * t, 3.0 + 0.1 * t, 0.2 + 0.05 * t); }

}  // namespace drl::test
