#pragma once
// The cells a ray crosses, in order: the grid traversal of Amanatides and Woo, "A fast voxel
// traversal algorithm for ray tracing" (Eurographics 1987), in 2D or 3D. Start and end are in
// cell units (point / resolution, in the grid's frame); the cell containing `end` is not
// visited (it is the return's cell, which the caller scores as a hit). Exact: every cell the
// segment passes through is visited once, in O(cells crossed).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>

namespace drl::detail {

/// Calls visit(cell) for each cell from the one containing `start` up to, not including, the
/// one containing `end`; visit returns false to stop. Non-finite input visits nothing.
template <int Dim, class Visit>
void traverseRay(const Eigen::Matrix<double, Dim, 1>& start,
                 const Eigen::Matrix<double, Dim, 1>& end, Visit visit) {
  using Cell = Eigen::Matrix<std::int32_t, Dim, 1>;
  if (!start.allFinite() || !end.allFinite()) return;
  Cell cell, last, step;
  Eigen::Matrix<double, Dim, 1> t_max, t_delta;
  const Eigen::Matrix<double, Dim, 1> d = end - start;
  int remaining = 0;  // cells to cross: the sum of the per-axis cell differences
  for (int a = 0; a < Dim; ++a) {
    cell[a] = static_cast<std::int32_t>(std::floor(start[a]));
    last[a] = static_cast<std::int32_t>(std::floor(end[a]));
    remaining += std::abs(last[a] - cell[a]);
    const double inf = std::numeric_limits<double>::infinity();
    if (d[a] > 0.0) {
      step[a] = 1;
      t_delta[a] = 1.0 / d[a];
      t_max[a] = (std::floor(start[a]) + 1.0 - start[a]) * t_delta[a];
    } else if (d[a] < 0.0) {
      step[a] = -1;
      t_delta[a] = -1.0 / d[a];
      t_max[a] = (start[a] - std::floor(start[a])) * t_delta[a];
    } else {
      step[a] = 0;
      t_delta[a] = inf;
      t_max[a] = inf;
    }
  }
  for (; remaining > 0; --remaining) {
    if (!visit(cell)) return;
    int axis = 0;
    for (int a = 1; a < Dim; ++a)
      if (t_max[a] < t_max[axis]) axis = a;
    cell[axis] += step[axis];
    t_max[axis] += t_delta[axis];
  }
}

}  // namespace drl::detail
