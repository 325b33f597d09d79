#pragma once
// A synthetic warehouse for the scale figures (200 x 100 m at 5 cm by default, 8 million
// cells): a hall of pallet-rack rows separated by aisles and cut by cross aisles into blocks,
// open floor along the dock wall (y = 0), and a few landmarks placed irregularly:
//   * dock bumpers along the dock wall at uneven spacing,
//   * an office block in the front-right corner,
//   * one pillar in each cross aisle, at a different place along it in every cross aisle.
// The rack rows repeat exactly. From inside an aisle, where none of the landmarks is in view,
// a scan fits several aisles alike: these are the shelf-row twins a global localizer has to
// report as ambiguous instead of picking one (warehouseTwinPoses gives the places to compare).
//
// The map is drawn as a laser-built map of such a hall looks: the outlines of what the laser
// sees are occupied (rack faces, walls, landmarks, two cells thick), the inside of a rack row
// and everything beyond the walls unknown, the floor free. So the occupied cells follow the
// outlines' length, not the hall's area (about 300 000 for the default hall).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/laser_scan.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/core/pose.hpp"
#include "drl/sim/laser_simulator.hpp"
#include "drl/sim/ray_caster.hpp"

namespace drl::sim {

struct WarehouseLayout {
  double width = 200.0;            // interior along x, m
  double depth = 100.0;            // interior along y, m
  double resolution = 0.05;        // m per cell
  double wall_thickness = 0.3;     // m
  double margin = 0.5;             // unknown border around the walls, m
  double rack_depth = 2.2;         // a back-to-back double rack row, m (along y)
  double aisle_width = 3.0;        // between two rack rows, m
  double cross_aisle_width = 5.0;  // between two blocks and at both ends, m (along x)
  double block_length = 45.0;      // nominal rack row length, m: the hall's width is divided
                                   // into the whole number of blocks nearest to it
  double front_fraction = 0.1;     // open floor along the dock wall, share of the depth (>= 3 m)
  double back_clearance = 3.0;     // floor between the last rack row and the back wall, m

  /// A hall of the default proportions `width` m wide (depth width / 2).
  static WarehouseLayout ofWidth(double width) {
    WarehouseLayout w;
    w.width = width;
    w.depth = 0.5 * width;
    return w;
  }
};

/// Where the racks, aisles and landmarks of a layout are, in the map frame (origin at the
/// inner corner of the dock wall and the left wall).
struct WarehousePlan {
  struct Box {
    double x0, y0, x1, y1;
    bool contains(const Eigen::Vector2d& p) const {
      return p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1;
    }
  };
  std::vector<Box> racks;               // one rack row of one block each
  std::vector<Box> landmarks;           // bumpers, office, pillars
  std::vector<double> aisle_centres_y;  // the aisles' centre lines (between rack rows)
  std::vector<double> cross_aisle_centres_x;
  int blocks = 0;
  double block_pitch = 0.0;             // x distance between the same place in neighbouring blocks
  double row_pitch = 0.0;               // y distance between the same place in neighbouring aisles
  double rack_x0 = 0.0, rack_y0 = 0.0;  // first rack's lower-left corner
};

inline WarehousePlan planWarehouse(const WarehouseLayout& w) {
  if (!(w.width >= 10.0 && w.depth >= 8.0 && w.width <= 2000.0 && w.depth <= 2000.0))
    throw Error("synthetic warehouse: width must be within [10, 2000] m and depth [8, 2000] m");
  if (!(w.rack_depth > 0.0 && w.aisle_width > 0.5 && w.cross_aisle_width > 0.5 &&
        w.block_length > 1.0 && w.back_clearance >= 0.0 && w.front_fraction >= 0.0))
    throw Error("synthetic warehouse: rack, aisle and block sizes must be positive");
  WarehousePlan plan;
  const double cross = w.cross_aisle_width;
  plan.blocks =
      std::max(1, static_cast<int>(std::lround((w.width - cross) / (w.block_length + cross))));
  const double length = (w.width - cross * (plan.blocks + 1)) / plan.blocks;
  if (!(length > 1.0))
    throw Error("synthetic warehouse: the hall is too narrow for its cross aisles");
  plan.block_pitch = length + cross;
  plan.row_pitch = w.rack_depth + w.aisle_width;
  const double front = std::max(3.0, w.front_fraction * w.depth);
  plan.rack_x0 = cross;
  plan.rack_y0 = front;
  const int rows = static_cast<int>(
      std::floor((w.depth - front - w.back_clearance + w.aisle_width) / plan.row_pitch));
  if (rows < 1) throw Error("synthetic warehouse: the hall is too shallow for one rack row");
  for (int b = 0; b < plan.blocks; ++b) {
    const double x0 = cross + b * plan.block_pitch;
    for (int r = 0; r < rows; ++r) {
      const double y0 = front + r * plan.row_pitch;
      plan.racks.push_back({x0, y0, x0 + length, y0 + w.rack_depth});
    }
  }
  for (int r = 0; r + 1 < rows; ++r)
    plan.aisle_centres_y.push_back(front + r * plan.row_pitch + w.rack_depth + 0.5 * w.aisle_width);
  for (int b = 0; b <= plan.blocks; ++b)
    plan.cross_aisle_centres_x.push_back(0.5 * cross + b * plan.block_pitch);

  // Landmarks. Uneven spacings from a fixed sequence (golden-ratio steps), so that no two
  // places along the dock wall or two cross aisles look alike.
  const auto uneven = [](int k) { return std::fmod(0.61803398875 * (k + 1), 1.0); };
  const int bumpers = std::max(2, static_cast<int>(w.width / 12.0));
  for (int k = 0; k < bumpers; ++k) {
    const double x = (k + 0.25 + 0.5 * uneven(k)) * w.width / bumpers;
    plan.landmarks.push_back({x - 0.3, 0.0, x + 0.3, 0.4});  // bumper pair at a dock door
  }
  const double office_w = std::min(12.0, 0.15 * w.width), office_d = std::min(6.0, 0.6 * front);
  plan.landmarks.push_back({w.width - office_w, 0.0, w.width, office_d});
  const double span_y0 = front, span_y1 = front + rows * plan.row_pitch - w.aisle_width;
  for (std::size_t k = 0; k < plan.cross_aisle_centres_x.size(); ++k) {
    const double x = plan.cross_aisle_centres_x[k];
    const double y = span_y0 + (0.1 + 0.8 * uneven(static_cast<int>(k) + 7)) * (span_y1 - span_y0);
    plan.landmarks.push_back({x - 0.25, y - 0.25, x + 0.25, y + 0.25});
  }
  return plan;
}

/// The warehouse as an occupancy grid (see the header comment for what is drawn).
inline OccupancyGrid makeSyntheticWarehouse(const WarehouseLayout& w) {
  if (!(w.resolution >= 0.01 && w.resolution <= 0.5))
    throw Error("synthetic warehouse: resolution must be within [0.01, 0.5] m");
  const WarehousePlan plan = planWarehouse(w);
  const double T = w.wall_thickness, M = w.margin, r = w.resolution;
  OccupancyGrid g;
  g.resolution = r;
  g.origin = makePose2(-(T + M), -(T + M), 0.0);
  g.width = static_cast<int>(std::ceil((w.width + 2.0 * (T + M)) / r - 1e-9));
  g.height = static_cast<int>(std::ceil((w.depth + 2.0 * (T + M)) / r - 1e-9));
  g.cells.assign(static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height),
                 OccupancyGrid::kUnknown);
  // Cell index range of a map-frame box (cells whose centre lies inside it).
  const auto cellRange = [&](double lo, double hi, double origin, int n) {
    const int a = std::max(0, static_cast<int>(std::ceil((lo - origin) / r - 0.5)));
    const int b = std::min(n - 1, static_cast<int>(std::floor((hi - origin) / r - 0.5)));
    return std::pair<int, int>{a, b};
  };
  const double ox = g.origin.translation().x(), oy = g.origin.translation().y();
  const auto fill = [&](const WarehousePlan::Box& b, std::int8_t value) {
    const auto [i0, i1] = cellRange(b.x0, b.x1, ox, g.width);
    const auto [j0, j1] = cellRange(b.y0, b.y1, oy, g.height);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) g.at(i, j) = value;
  };
  // An outline two cells thick just inside the box, the inside unknown (a laser sees faces).
  const auto outline = [&](const WarehousePlan::Box& b) {
    const double t = std::min(2.0 * r, 0.5 * std::min(b.x1 - b.x0, b.y1 - b.y0));
    fill(b, OccupancyGrid::kUnknown);
    fill({b.x0, b.y0, b.x1, b.y0 + t}, OccupancyGrid::kOccupied);
    fill({b.x0, b.y1 - t, b.x1, b.y1}, OccupancyGrid::kOccupied);
    fill({b.x0, b.y0, b.x0 + t, b.y1}, OccupancyGrid::kOccupied);
    fill({b.x1 - t, b.y0, b.x1, b.y1}, OccupancyGrid::kOccupied);
  };
  fill({-T, -T, w.width + T, w.depth + T}, OccupancyGrid::kOccupied);  // the walls' band
  fill({0.0, 0.0, w.width, w.depth}, OccupancyGrid::kFree);
  // Only the walls' inner two cells stay occupied: beyond them a laser sees nothing.
  fill({-T, -T, w.width + T, -2.0 * r}, OccupancyGrid::kUnknown);
  fill({-T, w.depth + 2.0 * r, w.width + T, w.depth + T}, OccupancyGrid::kUnknown);
  fill({-T, -T, -2.0 * r, w.depth + T}, OccupancyGrid::kUnknown);
  fill({w.width + 2.0 * r, -T, w.width + T, w.depth + T}, OccupancyGrid::kUnknown);
  for (const auto& b : plan.racks) outline(b);
  for (const auto& b : plan.landmarks) outline(b);
  return g;
}

/// The places whose surroundings repeat `p`'s if no landmark is in view: the same spot one
/// block to either side and one aisle up or down (and both).
inline std::vector<Pose2> warehouseTwinPoses(const WarehousePlan& plan, const Pose2& p) {
  std::vector<Pose2> twins;
  const Eigen::Vector2d t = p.translation();
  for (int db = -1; db <= 1; ++db) {
    for (int dr = -1; dr <= 1; ++dr) {
      if (db == 0 && dr == 0) continue;
      Pose2 q = p;
      q.translation() = t + Eigen::Vector2d(db * plan.block_pitch, dr * plan.row_pitch);
      twins.push_back(q);
    }
  }
  return twins;
}

/// True when every cell within `clearance` (m) of p is free.
inline bool isClearFloor(const OccupancyGrid& g, const Eigen::Vector2d& p, double clearance) {
  const int n = static_cast<int>(std::ceil(clearance / g.resolution));
  int ci, cj;
  if (!g.cellOf(p, ci, cj)) return false;
  for (int dj = -n; dj <= n; ++dj) {
    for (int di = -n; di <= n; ++di) {
      if (di * di + dj * dj > n * n) continue;
      if (!g.inside(ci + di, cj + dj) || g.at(ci + di, cj + dj) != OccupancyGrid::kFree)
        return false;
    }
  }
  return true;
}

/// Share of `scan`'s points (base frame) that miss the map with the robot at `pose`: no
/// occupied cell within `tolerance` (m; 5 cm, the validators' default inlier distance) of
/// them. About 0 at the truth; a rival pose where it
/// is as small fits the scan as well, whatever the ranges from there would be (sliding along a
/// corridor keeps every point on its wall). This is the fit a localizer scores, computed here
/// on the grid's cells alone.
inline double offMapShare(const OccupancyGrid& g, const PointCloud& scan, const Pose2& pose,
                          double tolerance = 0.05) {
  const int n = static_cast<int>(std::ceil(tolerance / g.resolution));
  const double t2 = tolerance * tolerance;
  std::size_t off = 0;
  for (const Eigen::Vector3f& q : scan.points) {
    const Eigen::Vector2d p = pose * Eigen::Vector2d(q.x(), q.y());
    int ci, cj;
    bool hit = false;
    if (g.cellOf(p, ci, cj)) {
      for (int dj = -n; dj <= n && !hit; ++dj) {
        for (int di = -n; di <= n && !hit; ++di) {
          if (g.inside(ci + di, cj + dj) && g.at(ci + di, cj + dj) == OccupancyGrid::kOccupied)
            hit = (g.cellCenter(ci + di, cj + dj) - p).squaredNorm() <= t2;
        }
      }
    }
    off += hit ? 0 : 1;
  }
  return scan.points.empty() ? 1.0
                             : static_cast<double>(off) / static_cast<double>(scan.points.size());
}

/// Up to `count` random poses (uniform position in [x0, x1] x [y0, y1], uniform heading) on
/// clear floor (isClearFloor with `clearance`), from `seed`; fewer when 100 000 draws do not
/// find them.
inline std::vector<Pose2> randomClearPoses(const OccupancyGrid& g, double x0, double y0, double x1,
                                           double y1, int count, std::uint64_t seed,
                                           double clearance = 0.5) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(x0, x1), uy(y0, y1),
      uyaw(-std::numbers::pi, std::numbers::pi);
  std::vector<Pose2> poses;
  for (int tries = 0; static_cast<int>(poses.size()) < count && tries < 100000; ++tries) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    const double yaw = uyaw(rng);
    if (isClearFloor(g, p, clearance)) poses.push_back(makePose2(p.x(), p.y(), yaw));
  }
  return poses;
}

/// The scan of a robot standing still at `base` (simulateScan: REP 117 ranges with the model's
/// noise) as a base-frame cloud: the finite returns through the laser's mount (no motion, so
/// nothing to de-skew).
inline PointCloud stationaryScanCloud(const RayCaster& caster, const Pose2& base,
                                      const LaserModel& model, std::mt19937_64& rng) {
  const LaserScan scan = simulateScan(
      caster, [&](double) { return base; }, 0.0, model, rng);
  PointCloud c;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r)) continue;
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    const Eigen::Vector2d q = model.mount * Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
    c.points.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()), 0.0f);
  }
  return c;
}

/// A 360 degree, 0.25 degree, 30 m laser at the base's origin with 1 cm noise, as warehouse
/// robots carry (the scale benchmarks and tests use it).
inline LaserModel warehouseLaser() {
  LaserModel m;
  m.angle_min = -std::numbers::pi;
  m.angle_increment = radians(0.25);
  m.beam_count = 1440;
  m.range_min = 0.1;
  m.range_max = 30.0;
  m.range_noise_sigma = 0.01;
  m.mount = makePose2(0.0, 0.0, 0.0);
  return m;
}

/// How far the scan taken at `truth` is from fitting one of its twin poses (on clear floor)
/// as well: the smallest offMapShare among them; 1 when no twin pose is on clear floor. Near 0
/// no scan can tell the places apart (a shelf-row twin, where the right answer of a global
/// search is "ambiguous"); a localizer that wants its best pose to fit clearly better than any
/// rival needs a good share.
inline double twinFitDifference(const OccupancyGrid& grid, const WarehousePlan& plan,
                                const PointCloud& scan, const Pose2& truth) {
  double smallest = 1.0;
  for (const Pose2& t : warehouseTwinPoses(plan, truth)) {
    if (!isClearFloor(grid, t.translation(), 0.5)) continue;
    smallest = std::min(smallest, offMapShare(grid, scan, t));
  }
  return smallest;
}

}  // namespace drl::sim
