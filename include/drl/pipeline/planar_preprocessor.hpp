#pragma once
// Sensor-cloud preprocessing for 3 DoF: project the assembled cloud (robot base frame) onto the
// plane, then run a compile-time filter chain (default: range, voxel grid, random sample to
// 500 points as in the paper's tests). Buffers are reused across scans.

#include <Eigen/Core>
#include <tuple>
#include <vector>

#include "drl/core/cloud_traits.hpp"
#include "drl/filters/filter_chain.hpp"
#include "drl/filters/random_sample.hpp"
#include "drl/filters/range_filter.hpp"
#include "drl/filters/voxel_grid.hpp"

namespace drl {

using DefaultPlanarChain = FilterChain<Eigen::Vector2f, RangeFilter, VoxelGrid<2>, RandomSample>;

template <class Chain = DefaultPlanarChain>
class PlanarPreprocessor {
 public:
  using Vec = Eigen::Vector2f;
  Chain chain;

  PlanarPreprocessor() = default;
  explicit PlanarPreprocessor(Chain c) : chain(std::move(c)) {}

  /// The sample size of the chain's sampling filter (a RandomSample; 0 without one) and a new
  /// one for the next apply(): what the Localizer's time budget adapts
  /// (drl/pipeline/update_time_budget.hpp).
  std::size_t maxPoints() const {
    std::size_t n = 0;
    std::apply(
        [&](const auto&... f) {
          (
              [&](const auto& filter) {
                if constexpr (requires { filter.maxPoints(); }) n = filter.maxPoints();
              }(f),
              ...);
        },
        chain.filters);
    return n;
  }
  void setMaxPoints(std::size_t n) {
    std::apply(
        [&](auto&... f) {
          (
              [&](auto& filter) {
                if constexpr (requires { filter.setMaxPoints(n); }) filter.setMaxPoints(n);
              }(f),
              ...);
        },
        chain.filters);
  }

  template <Cloud C>
  void apply(const C& in, std::vector<Vec>& out) {
    const std::size_t n = cloudSize(in);
    projected_.clear();
    projected_.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f p = cloudPoint(in, i);
      if (p.allFinite()) projected_.emplace_back(p.x(), p.y());
    }
    chain.apply(projected_, out);
  }

 private:
  std::vector<Vec> projected_;
};

/// The default 3 DoF preprocessor: ranges in [min_range, max_range], voxel leaf, at most
/// max_points points (seeded random sample).
inline PlanarPreprocessor<> makePlanarPreprocessor(float min_range = 0.0f, float max_range = 1e9f,
                                                   float voxel = 0.02f,
                                                   std::size_t max_points = 500,
                                                   std::uint64_t seed = 42) {
  return PlanarPreprocessor<>(DefaultPlanarChain(
      RangeFilter{min_range, max_range}, VoxelGrid<2>(voxel), RandomSample(max_points, seed)));
}

}  // namespace drl
