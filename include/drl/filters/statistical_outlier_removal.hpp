#pragma once
// Statistical outlier removal (as PCL's StatisticalOutlierRemoval): for every point the mean
// distance to its k nearest neighbours; points whose mean exceeds mean + stddev_mult * stddev
// of all those means are dropped. Isolated returns (flying pixels at depth edges, dust) have
// far neighbours and go; points on surfaces stay.
//
// Neighbours come from drl::NeighbourGrid with a cell sized to k, rebuilt per call into kept
// buffers (no allocation once warm). A point with no neighbour at all is an outlier.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/filters/neighbour_grid.hpp"

namespace drl {

class StatisticalOutlierRemoval {
 public:
  explicit StatisticalOutlierRemoval(std::size_t k = 16, float stddev_mult = 1.0f,
                                     bool negative = false)
      : k_(k), mult_(stddev_mult), negative_(negative) {
    if (k == 0) throw Error("statistical outlier removal: k must be >= 1");
    if (!std::isfinite(stddev_mult)) {
      throw Error("statistical outlier removal: stddev multiplier must be finite");
    }
  }

  /// Cell of the neighbour grid; 0 (the default) sizes it from the data on every call.
  void setCellSize(float cell) { cell_ = cell; }

  /// out = the inliers (or, with `negative`, the outliers) in input order. Non-finite points
  /// are dropped. `out` must not alias `in`.
  void filter(const std::vector<Eigen::Vector3f>& in, std::vector<Eigen::Vector3f>& out) {
    out.clear();
    kept_.clear();
    mean_distance_.assign(in.size(), std::numeric_limits<float>::infinity());
    if (cell_ > 0.0f) {
      grid_.build(in, cell_);
    } else {
      grid_.suggestCellSize(in, k_);  // builds the grid
    }
    double sum = 0.0, sum2 = 0.0;
    std::size_t n = 0;
    grid_.forEachKnn(k_, neighbours_, [&](std::uint32_t i, const auto& nb) {
      if (nb.empty()) return;
      float s = 0.0f;
      for (const auto& x : nb) s += std::sqrt(x.first);
      const float mean = s / static_cast<float>(nb.size());
      mean_distance_[i] = mean;
      sum += mean;
      sum2 += static_cast<double>(mean) * mean;
      ++n;
    });
    if (n == 0) {
      threshold_ = 0.0f;
    } else {
      const double mean = sum / static_cast<double>(n);
      const double var = std::max(0.0, sum2 / static_cast<double>(n) - mean * mean);
      threshold_ = static_cast<float>(mean + mult_ * std::sqrt(var));
    }
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (!in[i].allFinite()) continue;
      const bool inlier = mean_distance_[i] <= threshold_;
      if (inlier != negative_) {
        out.push_back(in[i]);
        kept_.push_back(static_cast<std::uint32_t>(i));
      }
    }
  }

  /// Indices into the last input of the points filter() kept (to filter parallel arrays such
  /// as normals or intensities the same way).
  const std::vector<std::uint32_t>& keptIndices() const { return kept_; }
  /// Mean k-NN distance above which the last call dropped points.
  float threshold() const { return threshold_; }

 private:
  std::size_t k_;
  float mult_;
  bool negative_;
  float cell_ = 0.0f;
  float threshold_ = 0.0f;
  NeighbourGrid grid_;
  std::vector<NeighbourGrid::Neighbour> neighbours_;
  std::vector<float> mean_distance_;
  std::vector<std::uint32_t> kept_;
};

}  // namespace drl
