#pragma once
// The 3 DoF occupancy updater: a log-odds occupancy grid over the map_server grid the planar
// map was made from, updated from each accepted scan with OctoMap's sensor model
// (drl/mapping/map_update_config.hpp): a hit in the cell of each return, a miss in every cell
// its ray crosses, so geometry that has gone away is cleared and geometry that appeared is
// added. A cell is scored at most once per scan (a hit wins over a miss), as OctoMap's
// insertPointCloud with discretize does. Only cells that cross the occupancy threshold change
// the planar map: their point is added or removed in place (ReferenceMap::insertPoint /
// removePoint, the lookup grid's incremental wavefront) and the line normals around them are
// re-estimated, so an update costs O(cells the rays cross + cells that changed), never
// O(map). The grid keeps map_server's -1 / 0 / 100 values, so it can be saved as a map
// (drl/io/map_image.hpp) at any time.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/grid_growth.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/filters/grid_map_normals.hpp"
#include "drl/mapping/map_update_config.hpp"
#include "drl/mapping/map_updater.hpp"
#include "drl/mapping/ray_misses.hpp"
#include "drl/search/nearest.hpp"

namespace drl {

class OccupancyGridUpdater {
 public:
  OccupancyGridUpdater() = default;
  /// `grid`: the map_server map the planar map was made from (planarMapFromGrid with
  /// `normal_radius`, as makePlanarMap does). An occupied cell is one >= occupied_value.
  OccupancyGridUpdater(OccupancyGrid grid, const OccupancyModel& model, double normal_radius,
                       int occupied_value = OccupancyGrid::kOccupied)
      : model_(model), grid_(std::move(grid)), window_(normal_radius, grid_.resolution) {
    model_.validate();
    if (!(grid_.resolution > 0.0) || grid_.width <= 0 || grid_.height <= 0 ||
        grid_.cells.size() != static_cast<std::size_t>(grid_.width) * grid_.height)
      throw Error("occupancy updater: the grid is empty or malformed");
    hit_ = OccupancyModel::logit(model_.hit);
    miss_ = OccupancyModel::logit(model_.miss);
    lo_ = OccupancyModel::logit(model_.clamp_min);
    hi_ = OccupancyModel::logit(model_.clamp_max);
    occupied_ = OccupancyModel::logit(model_.occupied_threshold);
    const float map_occupied = static_cast<float>(OccupancyModel::logit(model_.map_occupied));
    const float map_free = static_cast<float>(OccupancyModel::logit(model_.map_free));
    log_odds_.resize(grid_.cells.size());
    for (std::size_t c = 0; c < grid_.cells.size(); ++c) {
      const std::int8_t v = grid_.cells[c];
      const bool occupied = v >= occupied_value;
      log_odds_[c] = occupied ? std::max(map_occupied, static_cast<float>(occupied_))
                     : v == OccupancyGrid::kUnknown ? 0.0f
                                                    : std::min(map_free, 0.0f);
      grid_.cells[c] = occupied                       ? OccupancyGrid::kOccupied
                       : v == OccupancyGrid::kUnknown ? OccupancyGrid::kUnknown
                                                      : OccupancyGrid::kFree;
    }
    scored_.assign(grid_.cells.size(), 0);
    point_of_cell_.assign(grid_.cells.size(), -1);
  }

  /// The current occupancy (map_server values), e.g. to save the updated map.
  const OccupancyGrid& grid() const { return grid_; }
  float logOdds(int i, int j) const { return log_odds_[index(i, j)]; }
  /// The far ends of the next update's beams that returned nothing, in the base frame (z
  /// ignored; ScanAssembler::append's no_return_ends, with the assembly's no_return_range):
  /// with model.no_return_range > 0 the next update() clears along them, then forgets them.
  /// Set before each Localizer::update (an empty span for a scan without such beams): a
  /// rejected scan's ends are replaced, never applied.
  void setNoReturnBeams(std::span<const Eigen::Vector3f> ends_in_base) {
    no_return_.clear();
    for (const Eigen::Vector3f& e : ends_in_base) no_return_.push_back(e.head<2>());
  }
  /// Cells that became occupied / free over all updates.
  std::uint64_t cellsAdded() const { return added_; }
  std::uint64_t cellsCleared() const { return cleared_; }

  template <class Map>
  bool update(Map& map, const MapUpdate<Eigen::Vector2f>& u) {
    if (grid_.cells.empty()) throw Error("occupancy updater: constructed without a grid");
    bind(map);
    if (++scan_ == 0) {  // the stamp wrapped: forget every older one
      std::fill(scored_.begin(), scored_.end(), 0);
      scan_ = 1;
    }
    changed_.clear();
    if (model_.grow) growFor(u);
    const Pose2 to_grid = grid_.origin.inverse(Eigen::Isometry);
    const double inv_res = 1.0 / grid_.resolution;
    const Eigen::Vector2d origin = to_grid * u.sensor_origin.head<2>();
    if (!origin.allFinite()) return false;
    const double max_range = model_.max_range > 0.0 ? model_.max_range : INFINITY;
    const double margin_cells = std::max(1.0, model_.clear_margin * inv_res);
    // Hits first: a cell holding a return this scan is not also cleared by another ray.
    // A return within one cell of a map point is that point seen again, and its cell gets the
    // hit: range noise and wall surfaces that lie on a cell boundary would otherwise put half
    // the returns of a wall into the free cells in front of it and thicken every wall by a
    // cell. A return with no map point that near is new geometry and scores its own cell.
    const float snap2 = static_cast<float>(grid_.resolution * grid_.resolution);
    for (const Eigen::Vector2f& p : u.cloud) {
      const Eigen::Vector2d e = to_grid * p.cast<double>();
      if (!e.allFinite() || (e - origin).norm() > max_range) continue;
      const Nearest near = map.search.nearest(p);
      std::size_t c;
      if (near.found() && near.squared_distance <= snap2 &&
          cellOfMapPoint(map.points[static_cast<std::size_t>(near.index)], c)) {
        score(static_cast<int>(c % static_cast<std::size_t>(grid_.width)),
              static_cast<int>(c / static_cast<std::size_t>(grid_.width)), hit_);
        continue;
      }
      int i, j;
      if (cellOfLocal(e * inv_res, i, j)) score(i, j, hit_);
    }
    for (const Eigen::Vector2f& p : u.cloud)
      castMisses(to_grid * p.cast<double>(), origin, max_range, margin_cells, false);
    // Beams that returned nothing clear their whole ray (there is no return to stop short
    // of), to no_return_range as the scan assembler placed their ends, at most max_range.
    if (model_.no_return_range > 0.0) {
      const Eigen::Matrix2d r = u.pose.linear().topLeftCorner<2, 2>();
      const Eigen::Vector2d t = u.pose.translation().head<2>();
      for (const Eigen::Vector2f& p : no_return_)
        castMisses(to_grid * (r * p.cast<double>() + t), origin, max_range, margin_cells, true);
    }
    no_return_.clear();
    if (changed_.empty()) return false;
    apply(map);
    return true;
  }

 private:
  /// With model.grow: extends the grid (unknown cells) so the sensor and every return within
  /// max_range lie inside; rare (the growth adds a margin), O(grid) when it happens.
  void growFor(const MapUpdate<Eigen::Vector2f>& u) {
    const Pose2 to_grid = grid_.origin.inverse(Eigen::Isometry);
    const Eigen::Vector2d origin = to_grid * u.sensor_origin.head<2>();
    if (!origin.allFinite()) return;
    const double max_range = model_.max_range > 0.0 ? model_.max_range : INFINITY;
    Eigen::Vector2d lo = origin, hi = origin;
    auto hold = [&](Eigen::Vector2d e) {
      if (!e.allFinite()) return;
      const double range = (e - origin).norm();
      if (range > max_range) e = origin + (e - origin) * (max_range / range);
      lo = lo.cwiseMin(e);
      hi = hi.cwiseMax(e);
    };
    for (const Eigen::Vector2f& p : u.cloud) hold(to_grid * p.cast<double>());
    if (model_.no_return_range > 0.0) {
      const Eigen::Matrix2d r = u.pose.linear().topLeftCorner<2, 2>();
      const Eigen::Vector2d t = u.pose.translation().head<2>();
      for (const Eigen::Vector2f& p : no_return_) hold(to_grid * (r * p.cast<double>() + t));
    }
    const double inv = 1.0 / grid_.resolution;
    auto cell = [&](const Eigen::Vector2d& v) {
      const Eigen::Vector2d c = (v * inv).array().floor();
      return Eigen::Vector2i(static_cast<int>(std::clamp(c.x(), -1e9, 1e9)),
                             static_cast<int>(std::clamp(c.y(), -1e9, 1e9)));
    };
    const detail::GridGrowth g =
        detail::growthToHold(grid_.width, grid_.height, cell(lo), cell(hi),
                             static_cast<int>(std::ceil(2.0 * inv)), 4.0e8, "occupancy updater");
    if (g.width == grid_.width && g.height == grid_.height) return;
    detail::regrid(grid_.cells, grid_.width, grid_.height, g, OccupancyGrid::kUnknown);
    detail::regrid(log_odds_, grid_.width, grid_.height, g, 0.0f);
    detail::regrid(scored_, grid_.width, grid_.height, g, std::uint32_t{0});
    detail::regrid(point_of_cell_, grid_.width, grid_.height, g, std::int32_t{-1});
    grid_.origin =
        grid_.origin * makePose2(-g.shift_i * grid_.resolution, -g.shift_j * grid_.resolution, 0.0);
    grid_.width = g.width;
    grid_.height = g.height;
  }

  /// A ray from the sensor (`origin`, grid frame, m) to `e`: misses along it up to
  /// clear_margin before the return, or, for a return beyond max_range or a beam with no
  /// return (`no_return`), all the way to e or max_range.
  void castMisses(Eigen::Vector2d e, const Eigen::Vector2d& origin, double max_range,
                  double margin_cells, bool no_return) {
    if (!e.allFinite()) return;
    const double inv_res = 1.0 / grid_.resolution;
    const Eigen::Vector2d o = origin * inv_res;
    const double range = (e - origin).norm();
    if (!(range > 0.0)) return;
    // A return beyond max_range clears its ray up to max_range only.
    const bool beyond = range > max_range;
    if (beyond) e = origin + (e - origin) * (max_range / range);
    const Eigen::Vector2d end = e * inv_res;
    const double cells = (end - o).norm();
    const double stop = beyond || no_return ? cells : cells - margin_cells;
    if (stop <= 0.0) return;
    // Two rules keep a ray from eroding static geometry it only grazes (a beam passing
    // along a pillar's face crosses the face's cells, whose other half holds the face):
    //  - a cell is cleared only where the ray passes within clear_width of its centre;
    //  - occupied cells are cleared only where the ray crosses at most two of them in a
    //    row: one crossing a line of cells (a removed wall, seen through) passes one or two,
    //    one running along it (grazing) passes many.
    const Eigen::Vector2d dir = (end - o) / cells;
    auto miss = [&](const Eigen::Vector2i& c) { missNearCentre(c, o, dir); };
    detail::scoreRayMisses<2>(
        o, o + dir * stop, run_,
        [&](const Eigen::Vector2i& c) {
          if (!grid_.inside(c.x(), c.y())) return detail::RayCell::Outside;
          return log_odds_[index(c.x(), c.y())] >= occupied_ ? detail::RayCell::Occupied
                                                             : detail::RayCell::Other;
        },
        miss, miss);
  }

  std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(grid_.width) +
           static_cast<std::size_t>(i);
  }
  bool cellOfLocal(const Eigen::Vector2d& cells, int& i, int& j) const {
    const double fi = std::floor(cells.x()), fj = std::floor(cells.y());
    if (!(fi >= 0 && fj >= 0 && fi < grid_.width && fj < grid_.height)) return false;
    i = static_cast<int>(fi);
    j = static_cast<int>(fj);
    return true;
  }
  /// A miss for cell c when the ray (from o along unit dir, in cells) passes within
  /// clear_width of its centre.
  void missNearCentre(const Eigen::Vector2i& c, const Eigen::Vector2d& o,
                      const Eigen::Vector2d& dir) {
    const Eigen::Vector2d to_centre = c.cast<double>().array() + 0.5 - o.array();
    if (std::abs(dir.x() * to_centre.y() - dir.y() * to_centre.x()) <= model_.clear_width)
      score(c.x(), c.y(), miss_);
  }
  bool cellOfMapPoint(const Eigen::Vector2f& p, std::size_t& c) const {
    int i, j;
    if (!grid_.cellOf(p.cast<double>(), i, j)) return false;
    c = index(i, j);
    return true;
  }

  /// One score per cell per scan; a cell whose state flips is queued for apply().
  void score(int i, int j, double delta) {
    const std::size_t c = index(i, j);
    if (scored_[c] == scan_) return;
    scored_[c] = scan_;
    float& l = log_odds_[c];
    const bool was = l >= occupied_;
    l = static_cast<float>(std::clamp(l + delta, lo_, hi_));
    if ((l >= occupied_) != was) changed_.push_back(c);
  }

  /// Map point index per occupied cell, from the map's points (once per map; again when the
  /// map was replaced, which its search revision tells).
  template <class Map>
  void bind(const Map& map) {
    if (bound_ && map.search.revision() == revision_) return;
    std::fill(point_of_cell_.begin(), point_of_cell_.end(), -1);
    for (std::size_t k = 0; k < map.points.size(); ++k) {
      std::size_t c;
      if (cellOfMapPoint(map.points[k], c)) point_of_cell_[c] = static_cast<std::int32_t>(k);
    }
    bound_ = true;
    revision_ = map.search.revision();
  }

  template <class Map>
  void apply(Map& map) {
    const auto w = static_cast<std::size_t>(grid_.width);
    for (std::size_t c : changed_) {
      const int i = static_cast<int>(c % w), j = static_cast<int>(c / w);
      if (log_odds_[c] >= occupied_) {
        grid_.cells[c] = OccupancyGrid::kOccupied;
        if (point_of_cell_[c] >= 0) continue;
        const Eigen::Vector2d centre = grid_.cellCenter(i, j);
        point_of_cell_[c] = static_cast<std::int32_t>(map.points.size());
        map.insertPoint(centre.cast<float>(), Eigen::Vector2f::Zero());
        ++added_;
      } else {
        grid_.cells[c] = OccupancyGrid::kFree;
        const std::int32_t k = point_of_cell_[c];
        if (k < 0) continue;
        point_of_cell_[c] = -1;
        // removePoint moves the last point to index k: its cell follows.
        std::size_t moved;
        const bool moves = static_cast<std::size_t>(k) + 1 != map.points.size();
        if (moves && cellOfMapPoint(map.points.back(), moved)) point_of_cell_[moved] = k;
        map.removePoint(static_cast<std::size_t>(k));
        ++cleared_;
      }
    }
    if (map.hasNormals()) updateNormals(map);
    revision_ = map.search.revision();
  }

  /// Line normals of the occupied cells within the normal window of a changed cell.
  template <class Map>
  void updateNormals(Map& map) {
    const auto w = static_cast<std::size_t>(grid_.width);
    const int k = window_.cells;
    for (std::size_t c : changed_) {
      const int ci = static_cast<int>(c % w), cj = static_cast<int>(c / w);
      for (int j = std::max(cj - k, 0); j <= std::min(cj + k, grid_.height - 1); ++j)
        for (int i = std::max(ci - k, 0); i <= std::min(ci + k, grid_.width - 1); ++i) {
          const std::int32_t p = point_of_cell_[index(i, j)];
          if (p < 0) continue;
          map.normals[static_cast<std::size_t>(p)] =
              gridCellNormal(grid_, i, j, window_).cast<float>();
        }
    }
  }

  OccupancyModel model_;
  OccupancyGrid grid_;
  GridNormalWindow window_{0.05, 0.05};
  double hit_ = 0, miss_ = 0, lo_ = 0, hi_ = 0, occupied_ = 0;
  std::vector<float> log_odds_;
  std::vector<std::uint32_t> scored_;        // scan stamp of each cell's last score
  std::vector<std::int32_t> point_of_cell_;  // map point of an occupied cell, or -1
  std::vector<std::size_t> changed_;         // cells that crossed the threshold this scan
  std::vector<Eigen::Vector2i> run_;         // occupied cells in a row along the current ray
  std::vector<Eigen::Vector2f> no_return_;   // ends of the next update's no-return beams (base)
  std::uint32_t scan_ = 0;
  bool bound_ = false;
  std::uint64_t revision_ = 0;
  std::uint64_t added_ = 0, cleared_ = 0;
};

}  // namespace drl
