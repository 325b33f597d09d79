#pragma once
// The scan on the branch-and-bound search lattice (drl/global/branch_and_bound_2d.hpp): each
// search point's likelihood-grid cell under each searched rotation, and the upper bound of a
// search node standing for 2^g consecutive rotations and 2^h x 2^h translations.
//
// Translations: level h of the max-pooled precomputation grids bounds 2^h x 2^h translations
// (Hess et al. 2016, drl/global/precomputation_grids.hpp).
//
// Rotations: Hess et al. make every rotation a root of its own; over a large map that is most
// of the search (a 30 m scan needs ~3 800 rotations at 5 cm). Here a node may also hold the
// rotations [lo, lo + 2^g), scored at c = lo + 2^(g-1). Under any rotation a of the node a scan
// point at range d lands at most d |a - c| step <= d 2^(g-1) step from where rotation c puts
// it, i.e. within e = ceil(d 2^(g-1) step / r) cells along each axis (the chord is shorter
// than the arc). The max of the grid over the node's 2^h translations widened by e on both
// sides therefore bounds the point under every rotation and translation of the node. Two reads
// per axis at the largest level L with 2^L <= 2^h + 2e cover that window exactly (one read at
// level L + 1 would be cheaper, but its looser bound scored 5-10 times more nodes on a
// synthetic warehouse); a point whose window is wider than two top-level windows adds the
// grid's maximum. Near points widen least, so the bound stays tight where most of a scan is.
// The bound is an upper bound of every leaf under the node, so the search stays exact on its
// lattice.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/global/likelihood_grid.hpp"
#include "drl/global/precomputation_grids.hpp"

namespace drl {

class ScanLattice {
 public:
  /// `points`: the search points (robot frame); `angles`: the rotations, consecutive entries
  /// `step` rad apart; rotation groups of up to 2^max_group_level rotations. `grid` and
  /// `pyramid` must outlive the lattice's use.
  void build(const std::vector<Eigen::Vector2f>& points, const std::vector<double>& angles,
             double step, const LikelihoodGrid& grid, const PrecomputationGrids& pyramid,
             int max_group_level) {
    if (pyramid.levels() < 1 || pyramid.levels() > kMaxLevels)
      throw Error("scan lattice: the precomputation grids need 1 to 16 levels");
    points_ = points.size();
    angles_ = static_cast<std::uint32_t>(angles.size());
    levels_ = pyramid.levels();
    for (int h = 0; h < levels_; ++h) level_[static_cast<std::size_t>(h)] = pyramid.level(h);
    // Rotated point cells relative to the grid: a point p at pose (R, r * t) lies in grid
    // cell floor(R p / r) + t - origin, so the per-rotation part is computed once.
    cell_x_.resize(angles.size() * points_);
    cell_y_.resize(angles.size() * points_);
    const float inv_r = 1.0f / grid.resolution();
    for (std::size_t a = 0; a < angles.size(); ++a) {
      const Eigen::Matrix2f R =
          Eigen::Rotation2Df(static_cast<float>(angles[a])).toRotationMatrix();
      for (std::size_t k = 0; k < points_; ++k) {
        const Eigen::Vector2f q = R * points[k] * inv_r;
        cell_x_[a * points_ + k] = static_cast<std::int32_t>(std::floor(q.x())) - grid.originX();
        cell_y_[a * points_ + k] = static_cast<std::int32_t>(std::floor(q.y())) - grid.originY();
      }
    }
    // A group of 2^g rotations is split as its translations are (search nodes go from
    // (g, h) to (g - 1, h - 1)), so g <= h: group levels up to the top translation level, and
    // none beyond the one holding every rotation.
    group_levels_ = 0;
    while (group_levels_ < std::min(max_group_level, levels_ - 1) &&
           (1u << group_levels_) < angles_)
      ++group_levels_;
    // Per node level (g >= 1, h = g .. top) and point: the window of 2^h cells widened by e
    // on both sides, W = 2^h + 2e, is covered exactly by two reads 2^L apart (W - 2^L <= 2^L)
    // per axis at the largest level L with 2^L <= W.
    reads_.assign(static_cast<std::size_t>(group_levels_) * levels_ * points_, {});
    for (int g = 1; g <= group_levels_; ++g) {
      const double arc = std::ldexp(step, g - 1) / grid.resolution();  // cells per m of range
      for (std::size_t k = 0; k < points_; ++k) {
        // + 0.01 cells: the float rounding of the rotated cells above.
        const double e = std::ceil(points[k].cast<double>().norm() * arc + 0.01);
        for (int h = g; h < levels_; ++h) {
          WidenedRead& r = reads_[readIndex(g, h) + k];
          const double width = std::ldexp(1.0, h) + 2.0 * e;
          int L = h;
          while (L + 1 < levels_ && std::ldexp(1.0, L + 1) <= width) ++L;
          if (width > std::ldexp(1.0, L + 1)) {
            r.level = kAnywhere;  // wider than two top-level windows
            continue;
          }
          r.level = static_cast<std::uint8_t>(L);
          r.shift = static_cast<std::int32_t>(e);
          r.second = static_cast<std::int32_t>(width - std::ldexp(1.0, L));
        }
      }
    }
  }

  std::uint32_t angles() const { return angles_; }
  std::size_t points() const { return points_; }
  /// Rotation groups hold up to 2^groupLevels() rotations.
  int groupLevels() const { return group_levels_; }

  /// Upper bound (a sum of grid values) of the score of every rotation in [lo, lo + 2^g) and
  /// translation in [tx, tx + 2^h) x [ty, ty + 2^h) (lattice cells), g <= h; for g = h = 0
  /// the score of that pose itself.
  std::uint32_t bound(std::uint32_t lo, int g, std::int32_t tx, std::int32_t ty, int h) const {
    if (g == 0) return sum(level_[static_cast<std::size_t>(h)], lo, tx, ty);
    const std::uint32_t centre = std::min(lo + (1u << (g - 1)), angles_ - 1);
    const std::int32_t* xs = cell_x_.data() + static_cast<std::size_t>(centre) * points_;
    const std::int32_t* ys = cell_y_.data() + static_cast<std::size_t>(centre) * points_;
    const WidenedRead* reads = reads_.data() + readIndex(g, h);
    std::uint32_t total = 0;
    for (std::size_t k = 0; k < points_; ++k) {
      const WidenedRead& r = reads[k];
      if (r.level == kAnywhere) {
        total += LikelihoodGrid::kMaxValue;
        continue;
      }
      const PrecomputationGrids::Level& L = level_[r.level];
      const std::int32_t x = xs[k] + tx - r.shift, y = ys[k] + ty - r.shift;
      const auto i = static_cast<std::uint32_t>(x + L.offset),
                 j = static_cast<std::uint32_t>(y + L.offset);
      const auto d = static_cast<std::uint32_t>(r.second);
      // 64-bit sums: a cell left of or below the grid wraps to a large unsigned value.
      if (std::uint64_t{i} + d < static_cast<std::uint64_t>(L.stride) &&
          std::uint64_t{j} + d < static_cast<std::uint64_t>(L.rows)) {
        // All four inside (the common case): two rows, no further checks.
        const std::uint8_t* row = L.data + static_cast<std::size_t>(j) * L.stride + i;
        const std::uint8_t* far_row = row + static_cast<std::size_t>(d) * L.stride;
        total += std::max(std::max(row[0], row[d]), std::max(far_row[0], far_row[d]));
      } else {
        total += std::max(std::max(L.at(x, y), L.at(x + r.second, y)),
                          std::max(L.at(x, y + r.second), L.at(x + r.second, y + r.second)));
      }
    }
    return total;
  }

 private:
  static constexpr int kMaxLevels = 16;
  static constexpr std::uint8_t kAnywhere = 255;

  /// Where a point of a rotation-group node reads: the level, the widening e, and the second
  /// read's distance (per axis) from the first.
  struct WidenedRead {
    std::uint8_t level = 0;
    std::int32_t shift = 0, second = 0;
  };

  std::size_t readIndex(int g, int h) const {
    return (static_cast<std::size_t>(g - 1) * static_cast<std::size_t>(levels_) +
            static_cast<std::size_t>(h)) *
           points_;
  }

  /// Sum of level L's values at the points' cells under rotation `angle`, translated by t.
  std::uint32_t sum(const PrecomputationGrids::Level& L, std::uint32_t angle, std::int32_t tx,
                    std::int32_t ty) const {
    const std::int32_t* xs = cell_x_.data() + static_cast<std::size_t>(angle) * points_;
    const std::int32_t* ys = cell_y_.data() + static_cast<std::size_t>(angle) * points_;
    const std::int32_t ox = tx + L.offset, oy = ty + L.offset;
    const auto stride = static_cast<std::uint32_t>(L.stride),
               rows = static_cast<std::uint32_t>(L.rows);
    std::uint32_t total = 0;
    for (std::size_t k = 0; k < points_; ++k) {
      const auto i = static_cast<std::uint32_t>(xs[k] + ox),
                 j = static_cast<std::uint32_t>(ys[k] + oy);
      if (i < stride && j < rows) total += L.data[static_cast<std::size_t>(j) * stride + i];
    }
    return total;
  }

  std::size_t points_ = 0;
  std::uint32_t angles_ = 0;
  int levels_ = 0, group_levels_ = 0;
  std::array<PrecomputationGrids::Level, kMaxLevels> level_{};
  std::vector<std::int32_t> cell_x_, cell_y_;  // [angle][point]
  std::vector<WidenedRead> reads_;             // [g - 1][h][point]
};

}  // namespace drl
