#pragma once
// Precomputed nearest-neighbour lookup grid over a static 2D map: every cell stores the index
// of the map point nearest to the cell centre (or -1 beyond max_distance), so a correspondence
// query is one array read (O(1)) instead of a tree descent. Built once per map by a brushfire
// (wavefront) propagation of nearest sites over 8-neighbours, which visits each cell a few
// times: O(cells). The returned distance is the exact distance from the query to the stored
// map point; only the choice of point is quantised to the cell (at most half a cell diagonal
// from the true nearest, and on a wall any nearby wall point serves point-to-line ICP alike).
//
// A map that changes (drl/mapping/) is updated in place: insert() and remove() re-run the
// wavefront only over the cells whose nearest point changes (drl/search/dynamic_brushfire.hpp),
// and a point beyond the grid grows it by a margin (a copy of the cells, rare).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/grid_growth.hpp"
#include "drl/search/dynamic_brushfire.hpp"
#include "drl/search/nearest.hpp"

namespace drl {

class LookupGrid2 {
 public:
  using Vec = Eigen::Vector2f;

  /// Cell size of the lookup grid (m); set before build(). Defaults to 1 cm.
  float resolution = 0.01f;

  void build(const std::vector<Vec>& points, float max_distance) {
    if (!(resolution > 0.0f)) throw Error("lookup grid: resolution must be positive");
    points_ = points;
    max_distance_ = max_distance;
    revision_ = detail::nextSearchRevision();
    cells_.clear();
    width_ = height_ = 0;
    if (points_.empty()) return;
    Vec lo = points_.front(), hi = points_.front();
    for (const auto& p : points_) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const float margin = max_distance + resolution;
    origin_ = lo - Vec::Constant(margin);
    const double w = std::ceil((hi.x() - lo.x() + 2 * margin) / resolution) + 1;
    const double h = std::ceil((hi.y() - lo.y() + 2 * margin) / resolution) + 1;
    if (w * h > 4.0e8) {
      throw Error(
          "lookup grid: map extent / resolution needs more than 400 M cells; use a kd-tree or a "
          "coarser grid");
    }
    width_ = static_cast<std::int32_t>(w);
    height_ = static_cast<std::int32_t>(h);
    cells_.assign(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_), -1);
    // The squared distance from a cell's centre to its site is recomputed from the site when
    // compared rather than kept in a second array over the whole grid: that array doubled the
    // peak memory of the build (10 MB on the Jarvis map, issue 12), and the recomputation gives
    // the same float, so the grid is the same.
    const auto siteDistance = [&](std::int32_t i, std::int32_t j, std::size_t c) {
      const std::int32_t site = cells_[c];
      return site < 0
                 ? std::numeric_limits<float>::infinity()
                 : detail::squaredDistance(center(i, j), points_[static_cast<std::size_t>(site)]);
    };

    std::deque<std::int32_t> queue;
    for (std::size_t k = 0; k < points_.size(); ++k) {
      std::int32_t i, j;
      cellOf(points_[k], i, j);
      const std::size_t c = index(i, j);
      const float d = detail::squaredDistance(center(i, j), points_[k]);
      if (d < siteDistance(i, j, c)) {
        if (cells_[c] < 0) queue.push_back(static_cast<std::int32_t>(c));
        cells_[c] = static_cast<std::int32_t>(k);
      }
    }
    // Propagate a cell further than max_distance so that queries anywhere inside a cell whose
    // site is within max_distance still find it; nearest() applies the exact bound.
    const float reach = max_distance + 1.5f * resolution;
    const float max_sq = reach * reach;
    while (!queue.empty()) {
      const std::int32_t c = queue.front();
      queue.pop_front();
      const std::int32_t ci = c % width_, cj = c / width_;
      const Vec& site = points_[static_cast<std::size_t>(cells_[static_cast<std::size_t>(c)])];
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          const std::int32_t ni = ci + di, nj = cj + dj;
          if ((di == 0 && dj == 0) || ni < 0 || nj < 0 || ni >= width_ || nj >= height_) continue;
          const std::size_t n = index(ni, nj);
          const float d = detail::squaredDistance(center(ni, nj), site);
          if (d <= max_sq && d < siteDistance(ni, nj, n)) {
            cells_[n] = cells_[static_cast<std::size_t>(c)];
            queue.push_back(static_cast<std::int32_t>(n));
          }
        }
      }
    }
  }

  float maxDistance() const { return max_distance_; }
  std::size_t cellCount() const { return cells_.size(); }
  std::size_t size() const { return points_.size(); }
  const std::vector<Vec>& points() const { return points_; }
  /// Changes at every build, insert and remove (see detail::MapKey).
  std::uint64_t revision() const { return revision_; }

  /// Adds map point `p` as index size() and updates the cells it is now nearest to; a point
  /// beyond the grid first grows it. Throws on a non-finite point (the map is unchanged).
  void insert(const Vec& p) {
    if (!p.allFinite()) throw Error("lookup grid: cannot insert a non-finite point");
    if (cells_.empty() && points_.empty()) {
      build({p}, max_distance_);
      return;
    }
    growToCover(p);
    Cells g{*this};
    detail::appendSite(g, points_, p, scratch_);
    revision_ = detail::nextSearchRevision();
  }

  /// Removes map point k; the last point takes index k (as in ReferenceMap::removePoint).
  void remove(std::int32_t k) {
    Cells g{*this};
    detail::removeSiteMovingLast(g, points_, k, scratch_, "lookup grid");
    revision_ = detail::nextSearchRevision();
  }

  /// Moves map point k to `p` and re-assigns the cells around its old and new places (as
  /// remove(k) then insert(p) would, but k keeps its index); a point beyond the grid first
  /// grows it. Throws on a non-finite point or no point k (the map is unchanged).
  void move(std::int32_t k, const Vec& p) {
    detail::checkMove(points_, k, p, "lookup grid");
    growToCover(p);
    Cells g{*this};
    detail::moveSite(g, points_, k, p, scratch_, "lookup grid");
    revision_ = detail::nextSearchRevision();
  }
  std::size_t memoryBytes() const { return cells_.size() * sizeof(std::int32_t); }

  /// What build() computed besides the cells, for a cache file (drl/pipeline/map_cache.hpp).
  struct Geometry {
    float resolution = 0.0f, max_distance = 0.0f;
    float origin_x = 0.0f, origin_y = 0.0f;
    std::int32_t width = 0, height = 0;
  };
  Geometry geometry() const {
    return {resolution, max_distance_, origin_.x(), origin_.y(), width_, height_};
  }
  /// Per cell (row-major, width x height) the index of its nearest map point, or -1.
  const std::vector<std::int32_t>& cells() const { return cells_; }

  /// The grid as build(points, g.max_distance) made it, from a cache: O(cells) to check, no
  /// propagation. Throws drl::Error when the parts do not fit together (a damaged cache), the
  /// grid then left empty.
  void restore(std::vector<Vec> points, const Geometry& g, std::vector<std::int32_t> cells) {
    points_.clear();
    cells_.clear();
    width_ = height_ = 0;
    revision_ = detail::nextSearchRevision();
    const auto bad = [](const std::string& what) {
      return Error("lookup grid: cannot restore: " + what);
    };
    if (!(g.resolution > 0.0f && std::isfinite(g.resolution) && g.max_distance >= 0.0f &&
          std::isfinite(g.max_distance) && std::isfinite(g.origin_x) && std::isfinite(g.origin_y)))
      throw bad("non-finite or non-positive geometry");
    if (g.width <= 0 || g.height <= 0 ||
        static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height) != cells.size())
      throw bad(std::to_string(cells.size()) + " cells for a " + std::to_string(g.width) + " x " +
                std::to_string(g.height) + " grid");
    const auto n = static_cast<std::int32_t>(points.size());
    for (const std::int32_t k : cells)
      if (k < -1 || k >= n) throw bad("a cell names map point " + std::to_string(k));
    for (const Vec& p : points)
      if (!p.allFinite()) throw bad("a non-finite map point");
    resolution = g.resolution;
    max_distance_ = g.max_distance;
    origin_ = Vec(g.origin_x, g.origin_y);
    width_ = g.width;
    height_ = g.height;
    points_ = std::move(points);
    cells_ = std::move(cells);
  }

  Nearest nearest(const Vec& q) const {
    Nearest out;
    const float fi = std::floor((q.x() - origin_.x()) / resolution);
    const float fj = std::floor((q.y() - origin_.y()) / resolution);
    // Written so that NaN queries fail the test too.
    if (!(fi >= 0.0f && fj >= 0.0f && fi < static_cast<float>(width_) &&
          fj < static_cast<float>(height_))) {
      return out;
    }
    const std::int32_t k =
        cells_[index(static_cast<std::int32_t>(fi), static_cast<std::int32_t>(fj))];
    return storedNearest(points_, k, q, max_distance_);
  }

 private:
  std::size_t index(std::int32_t i, std::int32_t j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(i);
  }
  void cellOf(const Vec& p, std::int32_t& i, std::int32_t& j) const {
    i = static_cast<std::int32_t>(std::floor((p.x() - origin_.x()) / resolution));
    j = static_cast<std::int32_t>(std::floor((p.y() - origin_.y()) / resolution));
  }
  Vec center(std::int32_t i, std::int32_t j) const {
    return origin_ + Vec((static_cast<float>(i) + 0.5f) * resolution,
                         (static_cast<float>(j) + 0.5f) * resolution);
  }

  /// The grid as drl/search/dynamic_brushfire.hpp sees it.
  struct Cells {
    using Vec = LookupGrid2::Vec;
    LookupGrid2& grid;
    bool cellOf(const Vec& p, std::size_t& cell) const {
      const float fi = std::floor((p.x() - grid.origin_.x()) / grid.resolution);
      const float fj = std::floor((p.y() - grid.origin_.y()) / grid.resolution);
      if (!(fi >= 0.0f && fj >= 0.0f && fi < static_cast<float>(grid.width_) &&
            fj < static_cast<float>(grid.height_)))
        return false;
      cell = grid.index(static_cast<std::int32_t>(fi), static_cast<std::int32_t>(fj));
      return true;
    }
    template <class F>
    void forNeighbours(std::size_t cell, F f) const {
      const auto ci = static_cast<std::int32_t>(cell % static_cast<std::size_t>(grid.width_));
      const auto cj = static_cast<std::int32_t>(cell / static_cast<std::size_t>(grid.width_));
      for (std::int32_t nj = std::max(cj - 1, 0); nj <= std::min(cj + 1, grid.height_ - 1); ++nj)
        for (std::int32_t ni = std::max(ci - 1, 0); ni <= std::min(ci + 1, grid.width_ - 1); ++ni)
          if (ni != ci || nj != cj) f(grid.index(ni, nj));
    }
    template <class F>
    void forCellsWithinReach(const Vec& p, F f) const {
      const float r = std::sqrt(reachSquared()) + grid.resolution;
      const auto lo = ((p - grid.origin_).array() - r) / grid.resolution;
      const auto hi = ((p - grid.origin_).array() + r) / grid.resolution;
      const auto i0 = static_cast<std::int32_t>(std::max(0.0f, std::floor(lo.x())));
      const auto j0 = static_cast<std::int32_t>(std::max(0.0f, std::floor(lo.y())));
      const auto i1 = static_cast<std::int32_t>(
          std::min<float>(static_cast<float>(grid.width_ - 1), std::floor(hi.x())));
      const auto j1 = static_cast<std::int32_t>(
          std::min<float>(static_cast<float>(grid.height_ - 1), std::floor(hi.y())));
      for (std::int32_t j = j0; j <= j1; ++j)
        for (std::int32_t i = i0; i <= i1; ++i) f(grid.index(i, j));
    }
    std::int32_t site(std::size_t cell) const { return grid.cells_[cell]; }
    void setSite(std::size_t cell, std::int32_t k) { grid.cells_[cell] = k; }
    Vec centre(std::size_t cell) const {
      const auto w = static_cast<std::size_t>(grid.width_);
      return grid.center(static_cast<std::int32_t>(cell % w), static_cast<std::int32_t>(cell / w));
    }
    const Vec& sitePoint(std::int32_t k) const { return grid.points_[static_cast<std::size_t>(k)]; }
    float reachSquared() const {
      const float reach = grid.max_distance_ + 1.5f * grid.resolution;
      return reach * reach;
    }
  };

  /// Grows the grid (keeping its cells) so that `p` and everything within reach of it lie
  /// inside, with a margin that makes growth rare for a map that keeps growing (SLAM).
  void growToCover(const Vec& p) {
    const float reach = max_distance_ + 1.5f * resolution;
    auto cell = [&](const Vec& q) {
      return Eigen::Vector2i(static_cast<int>(std::floor((q.x() - origin_.x()) / resolution)),
                             static_cast<int>(std::floor((q.y() - origin_.y()) / resolution)));
    };
    const detail::GridGrowth g = detail::growthToHold(
        width_, height_, cell(p - Vec::Constant(reach)), cell(p + Vec::Constant(reach)),
        static_cast<int>(std::ceil(2.0f / resolution)), 4.0e8, "lookup grid");
    if (g.width == width_ && g.height == height_) return;
    detail::regrid(cells_, width_, height_, g, std::int32_t{-1});
    origin_ -=
        Vec(static_cast<float>(g.shift_i) * resolution, static_cast<float>(g.shift_j) * resolution);
    width_ = g.width;
    height_ = g.height;
  }

  std::vector<Vec> points_;
  std::vector<std::int32_t> cells_;
  detail::BrushfireScratch scratch_;
  std::uint64_t revision_ = 0;
  Vec origin_ = Vec::Zero();
  std::int32_t width_ = 0, height_ = 0;
  float max_distance_ = 1.0f;
};

}  // namespace drl
