#pragma once
// Multi-resolution max-pooled score grids for branch-and-bound scan matching (Hess et al.
// 2016, "Real-Time Loop Closure in 2D LIDAR SLAM", Cartographer's
// "precomputation grids"; Olson 2009 uses the two-level version of the same idea).
//
// Level h stores, at cell (x, y), the maximum of the likelihood grid over the 2^h x 2^h
// window [x, x + 2^h) x [y, y + 2^h). A search node at level h stands for every translation
// (x + a, y + b), 0 <= a, b < 2^h, on the finest lattice; summing level-h values over the
// scan points therefore bounds the score of every one of those translations from above
// (max of a sum <= sum of the maxima), and a node whose bound is below the best score found
// so far is pruned with all its descendants.
//
// Level h is built from level h - 1 as the maximum of four shifted reads (the windows
// [x, x + 2^(h-1)) and [x + 2^(h-1), x + 2^h) tile [x, x + 2^h) in each axis), so the whole
// pyramid costs O(levels * cells). Windows hanging over the low edge of the map need cells at
// negative x down to -(2^h - 1): each level is stored with that much padding.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/global/likelihood_grid.hpp"

namespace drl {

class PrecomputationGrids {
 public:
  /// Raw access to one level for the scoring loop: the value at base-grid cell (x, y) is
  /// data[(y + offset) * stride + (x + offset)] when 0 <= x + offset < stride and
  /// 0 <= y + offset < rows, 0 otherwise.
  struct Level {
    const std::uint8_t* data = nullptr;
    std::int32_t offset = 0;
    std::int32_t stride = 0;
    std::int32_t rows = 0;

    std::uint8_t at(std::int32_t x, std::int32_t y) const {
      const auto i = static_cast<std::uint32_t>(x + offset),
                 j = static_cast<std::uint32_t>(y + offset);
      if (i >= static_cast<std::uint32_t>(stride) || j >= static_cast<std::uint32_t>(rows))
        return 0;
      return data[static_cast<std::size_t>(j) * static_cast<std::size_t>(stride) + i];
    }
  };

  PrecomputationGrids() = default;

  /// Builds `levels` levels (level 0 is the grid itself); levels in [1, 16].
  void build(const LikelihoodGrid& grid, int levels) {
    if (levels < 1 || levels > 16)
      throw Error("precomputation grids: levels must be within [1, 16]");
    levels_.assign(static_cast<std::size_t>(levels), {});
    width_ = grid.width();
    height_ = grid.height();
    for (int h = 0; h < levels; ++h) {
      Storage& L = levels_[static_cast<std::size_t>(h)];
      L.offset = (1 << h) - 1;
      L.stride = width_ + L.offset;
      L.rows = height_ + L.offset;
      L.cells.assign(static_cast<std::size_t>(L.stride) * static_cast<std::size_t>(L.rows), 0);
      if (h == 0) {
        L.cells = grid.cells();
        continue;
      }
      const Level prev = level(h - 1);
      const std::int32_t s = 1 << (h - 1);
      for (std::int32_t y = -L.offset; y < height_; ++y) {
        for (std::int32_t x = -L.offset; x < width_; ++x) {
          const std::uint8_t m = std::max(std::max(prev.at(x, y), prev.at(x + s, y)),
                                          std::max(prev.at(x, y + s), prev.at(x + s, y + s)));
          L.cells[static_cast<std::size_t>(y + L.offset) * static_cast<std::size_t>(L.stride) +
                  static_cast<std::size_t>(x + L.offset)] = m;
        }
      }
    }
  }

  int levels() const { return static_cast<int>(levels_.size()); }
  bool empty() const { return levels_.empty(); }
  std::int32_t width() const { return width_; }
  std::int32_t height() const { return height_; }

  Level level(int h) const {
    const Storage& L = levels_[static_cast<std::size_t>(h)];
    return Level{L.cells.data(), L.offset, L.stride, L.rows};
  }
  /// Max of the likelihood grid over [x, x + 2^h) x [y, y + 2^h) (0 outside the map).
  std::uint8_t at(int h, std::int32_t x, std::int32_t y) const { return level(h).at(x, y); }

 private:
  struct Storage {
    std::vector<std::uint8_t> cells;
    std::int32_t offset = 0, stride = 0, rows = 0;
  };
  std::vector<Storage> levels_;
  std::int32_t width_ = 0, height_ = 0;
};

}  // namespace drl
