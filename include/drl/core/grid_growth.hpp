#pragma once
// Growing a row-major 2D grid that must keep its cells where they are in the world: the
// lookup grid of a map that gains points beyond it, the occupancy grid of a map that is being
// explored (SLAM). Growth adds whole cells on the sides that need them, plus a margin of a
// quarter of the grid's extent (at least `min_margin` cells), so a map that keeps growing
// regrows O(log size) times and each update stays O(cells it touches) amortised.

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "drl/core/error.hpp"

namespace drl::detail {

struct GridGrowth {
  int shift_i = 0, shift_j = 0;  // old cell (i, j) is new cell (i + shift_i, j + shift_j)
  int width = 0, height = 0;     // the new size
};

/// The growth of a width x height grid that makes cells lo .. hi (inclusive, in the old
/// grid's cell coordinates, possibly outside it) inside; none (the old size, no shift) when
/// they already are. Throws drl::Error naming `what` beyond max_cells.
inline GridGrowth growthToHold(int width, int height, const Eigen::Vector2i& lo,
                               const Eigen::Vector2i& hi, int min_margin, double max_cells,
                               const char* what) {
  GridGrowth g{0, 0, width, height};
  if (lo.x() >= 0 && lo.y() >= 0 && hi.x() < width && hi.y() < height) return g;
  // Only the sides that must grow get the margin: a corridor explored along x keeps its height.
  const int margin = std::max(min_margin, std::max(width, height) / 4);
  const int new_lo_i = lo.x() < 0 ? lo.x() - margin : 0;
  const int new_lo_j = lo.y() < 0 ? lo.y() - margin : 0;
  const int new_hi_i = hi.x() >= width ? hi.x() + margin : width - 1;
  const int new_hi_j = hi.y() >= height ? hi.y() + margin : height - 1;
  const double cells = (static_cast<double>(new_hi_i) - new_lo_i + 1.0) *
                       (static_cast<double>(new_hi_j) - new_lo_j + 1.0);
  if (cells > max_cells)
    throw Error(std::string(what) + ": growing the map past " +
                std::to_string(static_cast<long long>(max_cells / 1e6)) +
                " M cells; use a coarser grid");
  g.shift_i = -new_lo_i;
  g.shift_j = -new_lo_j;
  g.width = new_hi_i - new_lo_i + 1;
  g.height = new_hi_j - new_lo_j + 1;
  return g;
}

/// Moves the cells of a width x height grid into the grown layout; new cells get `fill`.
template <class T>
void regrid(std::vector<T>& cells, int width, int height, const GridGrowth& g, const T& fill) {
  std::vector<T> grown(static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height),
                       fill);
  for (int j = 0; j < height; ++j)
    std::copy_n(cells.begin() + static_cast<std::ptrdiff_t>(j) * width, width,
                grown.begin() + static_cast<std::ptrdiff_t>(j + g.shift_j) * g.width + g.shift_i);
  cells.swap(grown);
}

}  // namespace drl::detail
