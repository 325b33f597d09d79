#pragma once
// Voxel grid downsampling (paper section 2.2): one point per occupied voxel, the centroid of
// the points that fell in it. Works in 2D or 3D on drl's point vectors. Uses sort-free hashing
// into a reusable open-addressing table (VoxelTable), so filtering a scan does not allocate
// once warm.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/voxel_table.hpp"

namespace drl {

template <int Dim>
class VoxelGrid {
 public:
  using Vec = Eigen::Matrix<float, Dim, 1>;

  explicit VoxelGrid(float leaf_size = 0.05f) : leaf_(leaf_size) {
    if (!(leaf_size > 0.0f)) throw Error("voxel grid: leaf size must be positive");
  }
  float leafSize() const { return leaf_; }

  /// out = voxel centroids of `in`, in first-seen order (deterministic). Non-finite points
  /// are skipped. `out` must not alias `in`.
  void filter(const std::vector<Vec>& in, std::vector<Vec>& out) {
    out.clear();
    table_.clear();
    table_.reserve(in.size());
    sums_.clear();
    counts_.clear();
    const float inv = 1.0f / leaf_;
    for (const Vec& p : in) {
      if (!p.allFinite()) continue;
      Key key;
      for (int d = 0; d < Dim; ++d) key[d] = static_cast<std::int64_t>(std::floor(p[d] * inv));
      const auto [index, inserted] = table_.insert(key, static_cast<std::uint32_t>(sums_.size()));
      if (inserted) {
        sums_.push_back(p.template cast<double>());
        counts_.push_back(1);
      } else {
        sums_[index] += p.template cast<double>();
        ++counts_[index];
      }
    }
    // No out.reserve(sums_.size()): an exact reserve reallocates whenever a scan has a few more
    // voxels than any before (test_steady_state.cpp found it); push_back grows geometrically.
    for (std::size_t i = 0; i < sums_.size(); ++i) {
      out.push_back((sums_[i] / static_cast<double>(counts_[i])).template cast<float>());
    }
  }

 private:
  using Key = Eigen::Matrix<std::int64_t, Dim, 1>;
  float leaf_;
  VoxelTable<Key> table_;  // voxel -> index into sums_ / counts_ (first-seen order)
  std::vector<Eigen::Matrix<double, Dim, 1>> sums_;
  std::vector<std::uint32_t> counts_;
};

}  // namespace drl
