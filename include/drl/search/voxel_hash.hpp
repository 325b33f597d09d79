#pragma once
// Precomputed nearest-neighbour lookup over a static 3D map, the 3D counterpart of
// LookupGrid2: every voxel within reach of the map stores the index of the map point nearest to
// the voxel centre, so a correspondence query is a hash probe and one array read (O(1)) instead
// of a tree descent. A dense 3D grid would waste memory on empty space (and cannot cover large
// outdoor maps), so voxels live in sparse 8x8x8 blocks found through an open-addressing hash
// of block coordinates (the voxel-block hashing of Niessner et al., "Real-time 3D
// reconstruction at scale using voxel hashing", 2013). Only blocks within max_distance of a map
// point are allocated.
//
// Accuracy: nearest() returns the exact distance from the query to the stored point; only the
// choice of point is quantised. For a query q in a voxel of centre c whose true nearest map
// point is p*, the stored point p_c (nearest to c) satisfies |q - p_c| <= |q - p*| + 2 |q - c|,
// i.e. at most one voxel diagonal (resolution * sqrt(3)) further than the true nearest, and far
// less on surfaces, where any nearby point of the same plane gives the same point-to-plane
// residual. Queries whose true nearest is within max_distance but whose stored point is just
// beyond it are reported as not found (a shell one voxel diagonal thick at the range limit).
//
// The stored index per voxel is computed exactly (a bounded kd-tree query from each voxel
// centre at build time) rather than by a brushfire propagation, which in 3D can hand a voxel a
// site that is not its nearest.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/voxel_table.hpp"
#include "drl/search/kdtree.hpp"
#include "drl/search/nearest.hpp"

namespace drl {

namespace detail {

/// Integer voxel coordinates (floor(p / resolution)) packed into one 64-bit key, 21 bits per
/// axis. Coordinates outside +-2^20 are rejected by the callers.
struct VoxelKey {
  static constexpr std::int32_t kLimit = 1 << 20;

  static std::uint64_t pack(std::int32_t x, std::int32_t y, std::int32_t z) {
    const auto ux = static_cast<std::uint64_t>(x + kLimit);
    const auto uy = static_cast<std::uint64_t>(y + kLimit);
    const auto uz = static_cast<std::uint64_t>(z + kLimit);
    return ux | (uy << 21) | (uz << 42);
  }
};

/// Packed voxel key -> dense index (int32, -1 = absent): the interface VoxelHash3 and NDT's
/// cell table use, over the shared VoxelTable.
class VoxelKeyTable {
 public:
  void clear() { table_.clear(); }
  void reserve(std::size_t n) { table_.reserve(n); }

  /// Index stored for `key`, or -1.
  std::int32_t find(std::uint64_t key) const {
    return static_cast<std::int32_t>(table_.find(key));  // kNone is -1 as int32
  }

  /// Index for `key`, inserting `next` (returned) when the key is new.
  std::int32_t insert(std::uint64_t key, std::int32_t next) {
    return static_cast<std::int32_t>(table_.insert(key, static_cast<std::uint32_t>(next)).first);
  }

  std::size_t size() const { return table_.size(); }
  std::size_t memoryBytes() const { return table_.memoryBytes(); }

 private:
  VoxelTable<std::uint64_t> table_;
};

}  // namespace detail

class VoxelHash3 {
 public:
  using Vec = Eigen::Vector3f;
  static constexpr int kBlockBits = 3;  // 8 x 8 x 8 voxels per block
  static constexpr std::int32_t kBlockSide = 1 << kBlockBits;
  static constexpr std::int32_t kBlockVoxels = kBlockSide * kBlockSide * kBlockSide;

  /// Voxel size (m); set before build(). Defaults to 5 cm.
  float resolution = 0.05f;

  void build(const std::vector<Vec>& points, float max_distance) {
    if (!(resolution > 0.0f)) throw Error("voxel hash: resolution must be positive");
    if (!(max_distance >= 0.0f)) throw Error("voxel hash: max_distance must be non-negative");
    points_ = points;
    max_distance_ = max_distance;
    inv_resolution_ = 1.0f / resolution;
    blocks_.clear();
    cells_.clear();
    block_keys_.clear();
    if (points_.empty()) return;

    // A voxel must hold a point when any query inside it has a map point within max_distance:
    // then the centre is within max_distance + half a voxel diagonal of that point.
    const float reach = max_distance + 0.5f * std::sqrt(3.0f) * resolution;
    for (const Vec& p : points_) {
      if (!p.allFinite()) throw Error("voxel hash: the map has a non-finite point");
      std::int32_t lo[3], hi[3];
      if (!voxelOf(p - Vec::Constant(reach), lo) || !voxelOf(p + Vec::Constant(reach), hi)) {
        throw Error("voxel hash: map extent / resolution exceeds the +-2^20 voxel key range");
      }
      for (std::int32_t bz = lo[2] >> kBlockBits; bz <= hi[2] >> kBlockBits; ++bz)
        for (std::int32_t by = lo[1] >> kBlockBits; by <= hi[1] >> kBlockBits; ++by)
          for (std::int32_t bx = lo[0] >> kBlockBits; bx <= hi[0] >> kBlockBits; ++bx) {
            const auto next = static_cast<std::int32_t>(block_keys_.size());
            if (blocks_.insert(packBlock(bx, by, bz), next) == next) {
              block_keys_.push_back({bx, by, bz});
            }
          }
    }

    KdTree3 tree;
    tree.build(points_, reach);
    cells_.assign(block_keys_.size() * static_cast<std::size_t>(kBlockVoxels), -1);
    for (std::size_t b = 0; b < block_keys_.size(); ++b) {
      const BlockCoord& bc = block_keys_[b];
      for (std::int32_t local = 0; local < kBlockVoxels; ++local) {
        const std::int32_t ix = (bc.x * kBlockSide) + (local & (kBlockSide - 1));
        const std::int32_t iy = (bc.y * kBlockSide) + ((local >> kBlockBits) & (kBlockSide - 1));
        const std::int32_t iz = (bc.z * kBlockSide) + (local >> (2 * kBlockBits));
        const Vec centre((static_cast<float>(ix) + 0.5f) * resolution,
                         (static_cast<float>(iy) + 0.5f) * resolution,
                         (static_cast<float>(iz) + 0.5f) * resolution);
        cells_[b * kBlockVoxels + static_cast<std::size_t>(local)] = tree.nearest(centre).index;
      }
    }
    block_keys_.clear();
    block_keys_.shrink_to_fit();
  }

  float maxDistance() const { return max_distance_; }

  /// Nearest stored map point for the query's voxel, with its exact squared distance;
  /// not found beyond max_distance, outside the allocated blocks or for non-finite queries.
  Nearest nearest(const Vec& q) const {
    Nearest out;
    std::int32_t v[3];
    if (!voxelOf(q, v)) return out;
    const std::int32_t block =
        blocks_.find(packBlock(v[0] >> kBlockBits, v[1] >> kBlockBits, v[2] >> kBlockBits));
    if (block < 0) return out;
    const std::int32_t local = (v[0] & (kBlockSide - 1)) |
                               ((v[1] & (kBlockSide - 1)) << kBlockBits) |
                               ((v[2] & (kBlockSide - 1)) << (2 * kBlockBits));
    const std::int32_t k =
        cells_[static_cast<std::size_t>(block) * kBlockVoxels + static_cast<std::size_t>(local)];
    return storedNearest(points_, k, q, max_distance_);
  }

  std::size_t blockCount() const { return blocks_.size(); }
  /// Allocated voxels (blocks * 512), including those left empty beyond the reach.
  std::size_t voxelCount() const { return cells_.size(); }
  /// Bytes held: voxel cells, hash table and the copy of the map points.
  std::size_t memoryBytes() const {
    return cells_.size() * sizeof(std::int32_t) + blocks_.memoryBytes() +
           points_.size() * sizeof(Vec);
  }

 private:
  struct BlockCoord {
    std::int32_t x, y, z;
  };

  static std::uint64_t packBlock(std::int32_t bx, std::int32_t by, std::int32_t bz) {
    return detail::VoxelKey::pack(bx, by, bz);
  }

  /// floor(p / resolution) per axis; false for non-finite points or keys out of range.
  bool voxelOf(const Vec& p, std::int32_t v[3]) const {
    constexpr float kMax = static_cast<float>(detail::VoxelKey::kLimit) * kBlockSide - 1.0f;
    for (int a = 0; a < 3; ++a) {
      const float f = std::floor(p[a] * inv_resolution_);
      if (!(f > -kMax && f < kMax)) return false;  // also rejects NaN
      v[a] = static_cast<std::int32_t>(f);
    }
    return true;
  }

  std::vector<Vec> points_;
  std::vector<std::int32_t> cells_;     // kBlockVoxels per block, map point index or -1
  detail::VoxelKeyTable blocks_;        // block key -> block number
  std::vector<BlockCoord> block_keys_;  // build scratch
  float max_distance_ = 1.0f;
  float inv_resolution_ = 20.0f;
};

}  // namespace drl
