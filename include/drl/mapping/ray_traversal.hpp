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
/// Where the ray leaves a cell through an edge or corner (equal exit times), the lower axis
/// steps first.
template <int Dim, class Visit>
void traverseRay(const Eigen::Matrix<double, Dim, 1>& start,
                 const Eigen::Matrix<double, Dim, 1>& end, Visit visit) {
  static_assert(Dim == 2 || Dim == 3, "traverseRay: 2D or 3D");
  using Cell = Eigen::Matrix<std::int32_t, Dim, 1>;
  if (!start.allFinite() || !end.allFinite()) return;
  // Per axis: the current cell, its step (-1, 0, +1), the ray parameter at which the ray
  // next crosses a cell boundary (t_max) and the parameter between boundaries (t_delta).
  // Kept in scalars rather than indexed arrays: stepping one axis of an array in memory and
  // then reading the whole cell for visit() stalls store-to-load forwarding on every cell.
  std::int32_t cell[3] = {0, 0, 0}, step[3] = {0, 0, 0};
  double t_max[3] = {0, 0, 0}, t_delta[3] = {0, 0, 0};
  int remaining = 0;  // cells to cross: the sum of the per-axis cell differences
  for (int a = 0; a < Dim; ++a) {
    const double d = end[a] - start[a];
    const double first = std::floor(start[a]);
    cell[a] = static_cast<std::int32_t>(first);
    remaining += std::abs(static_cast<std::int32_t>(std::floor(end[a])) - cell[a]);
    const double inf = std::numeric_limits<double>::infinity();
    if (d > 0.0) {
      step[a] = 1;
      t_delta[a] = 1.0 / d;
      t_max[a] = (first + 1.0 - start[a]) * t_delta[a];
    } else if (d < 0.0) {
      step[a] = -1;
      t_delta[a] = -1.0 / d;
      t_max[a] = (start[a] - first) * t_delta[a];
    } else {
      t_delta[a] = inf;
      t_max[a] = inf;
    }
  }
  std::int32_t x = cell[0], y = cell[1], z = cell[2];
  double tx = t_max[0], ty = t_max[1],
         tz = Dim == 3 ? t_max[2] : std::numeric_limits<double>::infinity();
  const double dx = t_delta[0], dy = t_delta[1], dz = t_delta[2];
  const std::int32_t sx = step[0], sy = step[1], sz = step[2];
  for (; remaining > 0; --remaining) {
    if constexpr (Dim == 3) {
      if (!visit(Cell(x, y, z))) return;
    } else {
      if (!visit(Cell(x, y))) return;
    }
    // The axis whose boundary comes first steps, without branches: which axis that is changes
    // from cell to cell unpredictably, and a mispredicted branch per cell cost more than the
    // step itself.
    const bool step_x = tx <= ty && tx <= tz;
    const bool step_y = !step_x && ty <= tz;
    const bool step_z = !step_x && !step_y;
    x += step_x ? sx : 0;
    y += step_y ? sy : 0;
    z += step_z ? sz : 0;
    tx += step_x ? dx : 0.0;
    ty += step_y ? dy : 0.0;
    tz += step_z ? dz : 0.0;
  }
}

}  // namespace drl::detail
