#pragma once
// Precomputed nearest-neighbour lookup grid over a static 2D map: every cell stores the index
// of the map point nearest to the cell centre (or -1 beyond max_distance), so a correspondence
// query is one array read (O(1)) instead of a tree descent. Built once per map by a brushfire
// (wavefront) propagation of nearest sites over 8-neighbours, which visits each cell a few
// times: O(cells). The returned distance is the exact distance from the query to the stored
// map point; only the choice of point is quantised to the cell (at most half a cell diagonal
// from the true nearest, and on a wall any nearby wall point serves point-to-line ICP alike).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <vector>

#include "drl/core/error.hpp"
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
    std::vector<float> best(cells_.size(), std::numeric_limits<float>::infinity());

    std::deque<std::int32_t> queue;
    for (std::size_t k = 0; k < points_.size(); ++k) {
      std::int32_t i, j;
      cellOf(points_[k], i, j);
      const std::size_t c = index(i, j);
      const float d = (center(i, j) - points_[k]).squaredNorm();
      if (d < best[c]) {
        if (cells_[c] < 0) queue.push_back(static_cast<std::int32_t>(c));
        best[c] = d;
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
          const float d = (center(ni, nj) - site).squaredNorm();
          if (d < best[n] && d <= max_sq) {
            best[n] = d;
            cells_[n] = cells_[static_cast<std::size_t>(c)];
            queue.push_back(static_cast<std::int32_t>(n));
          }
        }
      }
    }
  }

  float maxDistance() const { return max_distance_; }
  std::size_t cellCount() const { return cells_.size(); }
  std::size_t memoryBytes() const { return cells_.size() * sizeof(std::int32_t); }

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

  std::vector<Vec> points_;
  std::vector<std::int32_t> cells_;
  Vec origin_ = Vec::Zero();
  std::int32_t width_ = 0, height_ = 0;
  float max_distance_ = 1.0f;
};

}  // namespace drl
