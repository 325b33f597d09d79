#pragma once
// Precomputed scan-match score grid over a static 2D map: each cell stores how well a scan
// point falling in it agrees with the map, a Gaussian of the distance from the cell centre to
// the nearest map point, quantised to 0..255 (Olson 2009, "Real-time correlative scan
// matching": the scan-to-map cost rasterised once into a lookup table).
// Scoring a pose is then one array read per scan point, which is what makes exhaustive and
// branch-and-bound searches over (x, y, yaw) affordable.
//
// The distances are exact point-to-cell-centre distances: every map point is splatted into
// the cells within the truncation radius (3 sigma by default), so no distance transform
// quantisation is added on top of the cell's own. Cells beyond the radius score 0, as does
// everything outside the grid.
//
// Cell (i, j) covers [origin + i*r, origin + (i+1)*r) x [...]; the origin is a whole multiple
// of the resolution so that translations on the lattice r * (tx, ty) shift a point's cell by
// exactly (tx, ty) (see BranchAndBound2D).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/finite_bounds.hpp"
#include "drl/global/likelihood_grid_config.hpp"

namespace drl {

class LikelihoodGrid {
 public:
  static constexpr int kMaxValue = 255;

  LikelihoodGrid() = default;
  explicit LikelihoodGrid(LikelihoodGridConfig c) : config_(c) {}

  /// Builds the grid over the bounding box of `points` grown by `margin` (m) on each side.
  void build(const std::vector<Eigen::Vector2f>& points, float margin = 0.0f) {
    const float r = config_.resolution;
    if (!(r > 0.0f) || !std::isfinite(r))
      throw Error("likelihood grid: resolution must be positive");
    const float sigma = sigma_ = config_.sigma > 0.0f ? config_.sigma : r;
    const float reach = std::max(config_.truncation_sigmas, 0.0f) * sigma;
    cells_.clear();
    width_ = height_ = 0;
    const FiniteBounds<Eigen::Vector2f> box = finiteBounds(points);
    if (box.finite == 0) return;
    const Eigen::Vector2f& lo = box.lo;
    const Eigen::Vector2f& hi = box.hi;
    const float pad = std::max(margin, 0.0f) + reach + r;
    origin_x_ = static_cast<std::int32_t>(std::floor((lo.x() - pad) / r));
    origin_y_ = static_cast<std::int32_t>(std::floor((lo.y() - pad) / r));
    const double w = std::ceil((hi.x() + pad) / r) - origin_x_ + 1;
    const double h = std::ceil((hi.y() + pad) / r) - origin_y_ + 1;
    if (w * h > 2.0e8)
      throw Error("likelihood grid: map extent / resolution needs more than 200 M cells");
    width_ = static_cast<std::int32_t>(w);
    height_ = static_cast<std::int32_t>(h);

    // Exact nearest squared distance (in cells^2) from each cell centre within reach.
    std::vector<float> d2(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_),
                          std::numeric_limits<float>::infinity());
    const float reach_c = reach / r;
    const float reach_c2 = reach_c * reach_c;
    const int k = static_cast<int>(std::ceil(reach_c)) + 1;
    for (const auto& p : points) {
      if (!p.allFinite()) continue;
      const float px = p.x() / r - static_cast<float>(origin_x_);
      const float py = p.y() / r - static_cast<float>(origin_y_);
      const int ci = static_cast<int>(std::floor(px)), cj = static_cast<int>(std::floor(py));
      for (int j = std::max(0, cj - k); j <= std::min(height_ - 1, cj + k); ++j) {
        const float dy = static_cast<float>(j) + 0.5f - py;
        for (int i = std::max(0, ci - k); i <= std::min(width_ - 1, ci + k); ++i) {
          const float dx = static_cast<float>(i) + 0.5f - px;
          float& c = d2[index(i, j)];
          c = std::min(c, dx * dx + dy * dy);
        }
      }
    }
    cells_.assign(d2.size(), 0);
    const float inv_2s2 = (r * r) / (2.0f * sigma * sigma);  // d2 is in cells^2
    for (std::size_t c = 0; c < d2.size(); ++c) {
      if (!(d2[c] <= reach_c2)) continue;
      cells_[c] = static_cast<std::uint8_t>(std::lround(kMaxValue * std::exp(-d2[c] * inv_2s2)));
    }
  }

  bool empty() const { return cells_.empty(); }
  float resolution() const { return config_.resolution; }
  float sigma() const { return sigma_; }
  const LikelihoodGridConfig& config() const { return config_; }
  std::int32_t width() const { return width_; }
  std::int32_t height() const { return height_; }
  /// Global lattice index of cell (0, 0): its lower-left corner is origin * resolution.
  std::int32_t originX() const { return origin_x_; }
  std::int32_t originY() const { return origin_y_; }

  /// Value of grid cell (i, j) (0 outside).
  std::uint8_t at(std::int32_t i, std::int32_t j) const {
    if (i < 0 || j < 0 || i >= width_ || j >= height_) return 0;
    return cells_[index(i, j)];
  }
  /// Score in [0, 1] at a map-frame point.
  double score(const Eigen::Vector2f& p) const {
    if (!p.allFinite() || empty()) return 0.0;
    const float fi = std::floor(p.x() / config_.resolution) - static_cast<float>(origin_x_);
    const float fj = std::floor(p.y() / config_.resolution) - static_cast<float>(origin_y_);
    if (!(fi >= 0.0f && fj >= 0.0f && fi < static_cast<float>(width_) &&
          fj < static_cast<float>(height_))) {
      return 0.0;
    }
    return at(static_cast<std::int32_t>(fi), static_cast<std::int32_t>(fj)) /
           static_cast<double>(kMaxValue);
  }
  const std::vector<std::uint8_t>& cells() const { return cells_; }

 private:
  std::size_t index(std::int32_t i, std::int32_t j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(i);
  }

  LikelihoodGridConfig config_;
  float sigma_ = 0.0f;
  std::int32_t origin_x_ = 0, origin_y_ = 0;
  std::int32_t width_ = 0, height_ = 0;
  std::vector<std::uint8_t> cells_;
};

}  // namespace drl
