#pragma once
// Free-space queries for placing simulated paths: a clearance map (Euclidean distance to the
// nearest cell that is not free) and a search for where a path of a given shape fits, used to
// pick default paths on maps the simulator knows nothing about.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/sim/trajectory_generator.hpp"

namespace drl::sim {

/// Distance (m) from each cell centre to the nearest centre of a cell that is not free
/// (occupied, unknown, or outside the map): exact Euclidean distance transform
/// (Felzenszwalb & Huttenlocher, "Distance Transforms of Sampled Functions", 2012), linear in
/// the number of cells, so it is cheap even for 1 cm maps of a whole building.
class ClearanceMap {
 public:
  explicit ClearanceMap(const OccupancyGrid& grid) : grid_(grid) {
    // Padded by one non-free cell on each side: outside the map counts as an obstacle.
    const int w = grid.width + 2, h = grid.height + 2;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    std::vector<double> d2(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0.0);
    for (int j = 0; j < grid.height; ++j) {
      for (int i = 0; i < grid.width; ++i) {
        d2[idx(i + 1, j + 1, w)] = grid.at(i, j) == OccupancyGrid::kFree ? kInf : 0.0;
      }
    }
    std::vector<double> f(static_cast<std::size_t>(std::max(w, h))), out(f.size());
    for (int i = 0; i < w; ++i) {  // columns
      for (int j = 0; j < h; ++j) f[static_cast<std::size_t>(j)] = d2[idx(i, j, w)];
      transform1d(f, h, out);
      for (int j = 0; j < h; ++j) d2[idx(i, j, w)] = out[static_cast<std::size_t>(j)];
    }
    for (int j = 0; j < h; ++j) {  // rows
      for (int i = 0; i < w; ++i) f[static_cast<std::size_t>(i)] = d2[idx(i, j, w)];
      transform1d(f, w, out);
      for (int i = 0; i < w; ++i) d2[idx(i, j, w)] = out[static_cast<std::size_t>(i)];
    }
    distance_.resize(grid.cells.size());
    for (int j = 0; j < grid.height; ++j) {
      for (int i = 0; i < grid.width; ++i) {
        distance_[idx(i, j, grid.width)] = std::sqrt(d2[idx(i + 1, j + 1, w)]) * grid.resolution;
      }
    }
  }

  /// Clearance at a map-frame point (of the cell containing it); 0 outside the map.
  double at(const Eigen::Vector2d& p) const {
    int i = 0, j = 0;
    return grid_.cellOf(p, i, j) ? distance_[idx(i, j, grid_.width)] : 0.0;
  }
  double at(int i, int j) const { return distance_[idx(i, j, grid_.width)]; }
  const OccupancyGrid& grid() const { return grid_; }

 private:
  static std::size_t idx(int i, int j, int w) {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(w) + static_cast<std::size_t>(i);
  }
  // 1D squared distance transform: lower envelope of parabolas rooted at every sample.
  static void transform1d(const std::vector<double>& f, int n, std::vector<double>& d) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    std::vector<int> v(static_cast<std::size_t>(n));
    std::vector<double> z(static_cast<std::size_t>(n) + 1);
    int k = -1;
    for (int q = 0; q < n; ++q) {
      const double fq = f[static_cast<std::size_t>(q)];
      if (!std::isfinite(fq)) continue;
      double s = 0.0;
      while (k >= 0) {
        const int p = v[static_cast<std::size_t>(k)];
        s = ((fq + q * q) - (f[static_cast<std::size_t>(p)] + p * p)) / (2.0 * (q - p));
        if (s > z[static_cast<std::size_t>(k)]) break;
        --k;
      }
      ++k;
      v[static_cast<std::size_t>(k)] = q;
      z[static_cast<std::size_t>(k)] = k == 0 ? -kInf : s;
      z[static_cast<std::size_t>(k) + 1] = kInf;
    }
    if (k < 0) {
      for (int q = 0; q < n; ++q) d[static_cast<std::size_t>(q)] = kInf;
      return;
    }
    int m = 0;
    for (int q = 0; q < n; ++q) {
      while (z[static_cast<std::size_t>(m) + 1] < q) ++m;
      const int p = v[static_cast<std::size_t>(m)];
      d[static_cast<std::size_t>(q)] = (q - p) * (q - p) + f[static_cast<std::size_t>(p)];
    }
  }

  const OccupancyGrid& grid_;
  std::vector<double> distance_;
};

struct PathPlacement {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double min_clearance = 0.0;  // smallest clearance along the path (m)
};

/// Finds where the centred shape `make_curve(radius)` (no rotation) fits with at least
/// `margin` metres of clearance everywhere along it. Radii are tried from max_radius down to
/// min_radius in 0.25 m steps and the first that fits anywhere wins; among its centres (a
/// lattice of ~0.1 m over the map) the one with the most clearance (in 5 cm bins) wins, ties
/// going to the centre closest to the centroid of the free space, so the path sits in the
/// middle of the largest open area. With `fixed_center`, only that centre is tried.
inline std::optional<PathPlacement> findPathPlacement(
    const ClearanceMap& clearance, const std::function<PlanarCurve(double)>& make_curve,
    double max_radius, double min_radius, double margin,
    std::optional<Eigen::Vector2d> fixed_center = std::nullopt) {
  const OccupancyGrid& g = clearance.grid();
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  std::size_t free_cells = 0;
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      if (g.at(i, j) == OccupancyGrid::kFree) {
        centroid += g.cellCenter(i, j);
        ++free_cells;
      }
    }
  }
  if (free_cells == 0) return std::nullopt;
  centroid /= static_cast<double>(free_cells);

  std::vector<Eigen::Vector2d> centers;
  if (fixed_center) {
    centers.push_back(*fixed_center);
  } else {
    const int stride = std::max(1, static_cast<int>(std::lround(0.1 / g.resolution)));
    for (int j = stride / 2; j < g.height; j += stride) {
      for (int i = stride / 2; i < g.width; i += stride) centers.push_back(g.cellCenter(i, j));
    }
  }
  constexpr int kSamples = 720;
  constexpr double kBin = 0.05;
  for (double r = max_radius; r >= min_radius - 1e-9; r -= 0.25) {
    const PlanarCurve curve = make_curve(r);
    std::vector<Eigen::Vector2d> samples(kSamples);
    for (int k = 0; k < kSamples; ++k)
      samples[static_cast<std::size_t>(k)] = curve.point(curve.u_end * k / kSamples);
    std::optional<PathPlacement> best;
    long best_bin = -1;
    double best_dist = 0.0;
    for (const Eigen::Vector2d& c : centers) {
      double worst = std::numeric_limits<double>::infinity();
      bool rejected = false;
      for (const Eigen::Vector2d& s : samples) {
        worst = std::min(worst, clearance.at(c + s));
        // Stop as soon as this centre can no longer fit or beat the best one.
        if (worst < margin || static_cast<long>(std::floor(worst / kBin)) < best_bin) {
          rejected = true;
          break;
        }
      }
      if (rejected) continue;
      const long bin = static_cast<long>(std::floor(worst / kBin));
      const double dist = (c - centroid).norm();
      if (!best || bin > best_bin || (bin == best_bin && dist < best_dist)) {
        best = PathPlacement{c, r, worst};
        best_bin = bin;
        best_dist = dist;
      }
    }
    if (best) return best;
  }
  return std::nullopt;
}

}  // namespace drl::sim
