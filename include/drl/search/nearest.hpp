#pragma once
// The correspondence-search contract shared by every search structure: build once over the
// reference (map) points, then answer "nearest map point within max_distance" queries.
//   void build(const std::vector<Vec>& points, float max_distance);
//   Nearest nearest(const Vec& query) const;   // index < 0 when nothing is within range
// Registration policies are templated on it, so the lookup is inlined in the hot loop.

#include <atomic>
#include <concepts>
#include <cstdint>
#include <vector>

namespace drl {

namespace detail {
/// A number no earlier call returned (in this process); 0 is never returned. Search
/// structures draw one at every build and every in-place update, so caches of per-map data
/// (detail::MapKey) notice a changed map in O(1).
inline std::uint64_t nextSearchRevision() {
  static std::atomic<std::uint64_t> last{0};
  return last.fetch_add(1, std::memory_order_relaxed) + 1;
}

/// (a - b).squaredNorm() of two 2D or 3D vectors, written out on the coordinates: Eigen's
/// expressions are fast only once inlined, which -O0 / -O1 builds (a user's Debug build, the
/// sanitizer test build) do not do, and this is the inner loop of every map build and update
/// (a kd-tree query per voxel, a brushfire step per cell): under the sanitizers VoxelHash3::build
/// is 4 times faster and LookupGrid2::build 2.4 times; Release code is as fast as before. Summed in
/// the order Eigen's unrolled squaredNorm() uses (x^2 + (y^2 + z^2)), so every distance, and so
/// every choice between equally near points, is what it was.
template <class Vec>
typename Vec::Scalar squaredDistance(const Vec& a, const Vec& b) {
  static_assert(Vec::SizeAtCompileTime == 2 || Vec::SizeAtCompileTime == 3,
                "squaredDistance: 2D or 3D vectors");
  const auto* pa = a.data();
  const auto* pb = b.data();
  const auto dx = pa[0] - pb[0], dy = pa[1] - pb[1];
  if constexpr (Vec::SizeAtCompileTime == 2) {
    return dx * dx + dy * dy;
  } else {
    const auto dz = pa[2] - pb[2];
    return dx * dx + (dy * dy + dz * dz);
  }
}
}  // namespace detail

struct Nearest {
  std::int32_t index = -1;
  float squared_distance = 0.0f;
  bool found() const { return index >= 0; }
};

/// The answer of a precomputed search (LookupGrid2, VoxelHash3) whose cell for the query
/// stores map point k (k < 0: none): found, with the exact squared distance, when that point
/// is within max_distance of the query.
template <class Vec>
Nearest storedNearest(const std::vector<Vec>& points, std::int32_t k, const Vec& query,
                      float max_distance) {
  Nearest out;
  if (k < 0) return out;
  const float d = detail::squaredDistance(points[static_cast<std::size_t>(k)], query);
  if (d > max_distance * max_distance) return out;
  out.index = k;
  out.squared_distance = d;
  return out;
}

template <class S, class Vec>
concept NearestSearch = requires(S s, const S cs, const std::vector<Vec>& pts, const Vec& q) {
  s.build(pts, 1.0f);
  { cs.nearest(q) } -> std::same_as<Nearest>;
  { cs.maxDistance() } -> std::convertible_to<float>;
};

}  // namespace drl
