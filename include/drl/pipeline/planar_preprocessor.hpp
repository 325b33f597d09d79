#pragma once
// Sensor-cloud preprocessing for 3 DoF: project the assembled cloud (robot base frame) onto the
// plane, then run a compile-time filter chain (default: range, voxel grid, random sample to
// 500 points as in the paper's tests). Buffers are reused across scans.

#include <Eigen/Core>
#include <concepts>
#include <cstddef>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "drl/core/buffer_growth.hpp"
#include "drl/core/cloud_traits.hpp"
#include "drl/filters/filter_chain.hpp"
#include "drl/filters/random_sample.hpp"
#include "drl/filters/range_filter.hpp"
#include "drl/filters/voxel_grid.hpp"

namespace drl {

using DefaultPlanarChain = FilterChain<Eigen::Vector2f, RangeFilter, VoxelGrid<2>, RandomSample>;

/// A filter that samples to a size that can be set (RandomSample): what a time budget adapts.
template <class F>
concept SamplingFilter = requires(F& f, std::size_t n) {
  f.setMaxPoints(n);
  { f.maxPoints() } -> std::convertible_to<std::size_t>;
};

namespace detail {
/// True when a filter of the chain (a tuple of filters) is a SamplingFilter.
template <class Filters>
struct ChainSamples : std::false_type {};
template <class... F>
struct ChainSamples<std::tuple<F...>> : std::bool_constant<(SamplingFilter<F> || ...)> {};
}  // namespace detail

template <class Chain = DefaultPlanarChain>
class PlanarPreprocessor {
 public:
  using Vec = Eigen::Vector2f;
  Chain chain;

  PlanarPreprocessor() = default;
  explicit PlanarPreprocessor(Chain c) : chain(std::move(c)) {}

  /// The sample size of the chain's sampling filter (a RandomSample) and a new one for the
  /// next apply(): what the Localizer's time budget adapts (drl/pipeline/update_time_budget.hpp).
  /// Only for chains that sample: without one there is nothing to adapt, and the Localizer
  /// refuses a budget.
  std::size_t maxPoints() const requires detail::ChainSamples<decltype(Chain::filters)>::value {
    std::size_t n = 0;
    std::apply(
        [&](const auto&... f) {
          (
              [&](const auto& filter) {
                if constexpr (SamplingFilter<std::remove_cvref_t<decltype(filter)>>)
                  n = filter.maxPoints();
              }(f),
              ...);
        },
        chain.filters);
    return n;
  }
  void setMaxPoints(std::size_t n) requires detail::ChainSamples<decltype(Chain::filters)>::value {
    std::apply(
        [&](auto&... f) {
          (
              [&](auto& filter) {
                if constexpr (SamplingFilter<std::remove_cvref_t<decltype(filter)>>)
                  filter.setMaxPoints(n);
              }(f),
              ...);
        },
        chain.filters);
  }

  template <Cloud C>
  void apply(const C& in, std::vector<Vec>& out) {
    const std::size_t n = cloudSize(in);
    projected_.clear();
    reserveGrowing(projected_, n);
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
