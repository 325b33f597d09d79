#pragma once
// Voxel grid downsampling (paper section 2.2): one point per occupied voxel, the centroid of
// the points that fell in it. Works in 2D or 3D on drl's point vectors. Uses sort-free hashing
// into a reusable open-addressing table, so filtering a scan does not allocate once warm.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drl/core/error.hpp"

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
    std::size_t cap = 16;
    while (cap < 2 * in.size()) cap <<= 1;
    if (slots_.size() < cap) slots_.resize(cap);
    ++generation_;
    if (generation_ == 0) {  // wrapped: clear stamps once every 2^32 calls
      for (auto& s : slots_) s.generation = 0;
      generation_ = 1;
    }
    sums_.clear();
    counts_.clear();
    const std::size_t mask = cap - 1;
    const float inv = 1.0f / leaf_;
    for (const Vec& p : in) {
      if (!p.allFinite()) continue;
      Eigen::Matrix<std::int64_t, Dim, 1> key;
      for (int d = 0; d < Dim; ++d) key[d] = static_cast<std::int64_t>(std::floor(p[d] * inv));
      std::uint64_t h = 1469598103934665603ull;
      for (int d = 0; d < Dim; ++d) h = (h ^ static_cast<std::uint64_t>(key[d])) * 1099511628211ull;
      std::size_t s = static_cast<std::size_t>(h ^ (h >> 29)) & mask;
      while (true) {
        Slot& slot = slots_[s];
        if (slot.generation != generation_) {
          slot.generation = generation_;
          slot.key = key;
          slot.index = static_cast<std::uint32_t>(sums_.size());
          sums_.push_back(p.template cast<double>());
          counts_.push_back(1);
          break;
        }
        if (slot.key == key) {
          sums_[slot.index] += p.template cast<double>();
          ++counts_[slot.index];
          break;
        }
        s = (s + 1) & mask;
      }
    }
    out.reserve(sums_.size());
    for (std::size_t i = 0; i < sums_.size(); ++i) {
      out.push_back((sums_[i] / static_cast<double>(counts_[i])).template cast<float>());
    }
  }

 private:
  struct Slot {
    std::uint32_t generation = 0;
    std::uint32_t index = 0;
    Eigen::Matrix<std::int64_t, Dim, 1> key;
  };
  float leaf_;
  std::uint32_t generation_ = 0;
  std::vector<Slot> slots_;
  std::vector<Eigen::Matrix<double, Dim, 1>> sums_;
  std::vector<std::uint32_t> counts_;
};

}  // namespace drl
