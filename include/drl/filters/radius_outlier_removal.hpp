#pragma once
// Radius outlier removal (as PCL's RadiusOutlierRemoval): keeps the points that have at least
// min_neighbours other points within `radius`. Cheaper than the statistical filter (counting
// stops at min_neighbours) and with a threshold in metres rather than relative to the cloud.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/filters/neighbour_grid.hpp"

namespace drl {

class RadiusOutlierRemoval {
 public:
  explicit RadiusOutlierRemoval(float radius = 0.05f, std::size_t min_neighbours = 4,
                                bool negative = false)
      : radius_(radius), min_(min_neighbours), negative_(negative) {
    if (!(radius > 0.0f) || !std::isfinite(radius)) {
      throw Error("radius outlier removal: radius must be > 0");
    }
  }

  /// out = points with enough neighbours (or the others, with `negative`), in input order.
  /// Non-finite points are dropped. `out` must not alias `in`.
  void filter(const std::vector<Eigen::Vector3f>& in, std::vector<Eigen::Vector3f>& out) {
    out.clear();
    kept_.clear();
    grid_.build(in, radius_);  // a 3 x 3 x 3 block of cells covers the whole sphere
    inlier_.assign(in.size(), 0);
    // Bounded by the radius (= the cell), the k nearest are always found in the 27 cells
    // around a point, and min_neighbours nearest are all it takes to decide.
    grid_.forEachKnn(
        min_, neighbours_, [&](std::uint32_t i, const auto& nb) { inlier_[i] = nb.size() >= min_; },
        radius_);
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (!in[i].allFinite()) continue;
      if ((inlier_[i] != 0) != negative_) {
        out.push_back(in[i]);
        kept_.push_back(static_cast<std::uint32_t>(i));
      }
    }
  }

  /// Indices into the last input of the points filter() kept.
  const std::vector<std::uint32_t>& keptIndices() const { return kept_; }

 private:
  float radius_;
  std::size_t min_;
  bool negative_;
  NeighbourGrid grid_;
  std::vector<NeighbourGrid::Neighbour> neighbours_;
  std::vector<std::uint32_t> kept_;
  std::vector<std::uint8_t> inlier_;
};

}  // namespace drl
