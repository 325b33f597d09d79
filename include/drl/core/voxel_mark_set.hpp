#pragma once
// A set of 3D voxel keys for keys that come in runs of neighbours, as the voxels of a ray do:
// the voxels a cloud's ray traversals mark (each scored once per cloud, OccupancyVoxelUpdater).
//
// Why not a VoxelTable of voxels: a cloud's rays cross the same voxels many times (every ray
// from the sensor passes the voxels near it; the 30 000-point cloud of bench_map_update
// crosses 304 000 voxels, 28 000 of them distinct), so the set is probed once per voxel
// crossed, and a hash probe per crossing was the largest cost of an occupancy update. Two
// representations, chosen per cloud by reset():
//  - dense: one bit per voxel of the box the caller says holds every key (the box of the
//    sensor origin and the rays' ends); a mark is a bit test, and emptying the set clears the
//    box's words, which reset() allows only where that costs no more than the caller's
//    bound (a few words per point of the cloud), so the cost follows the points;
//  - blocks: otherwise (a box too large, e.g. a far return without max_range), blocks of
//    4 x 4 x 4 voxels with one 64-bit mask each in a VoxelTable; consecutive voxels of a ray
//    fall in the previous one's block about three times in four, and then a mark is a bit
//    test on the cached block.

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "drl/core/voxel_table.hpp"

namespace drl {

class VoxelMarkSet {
 public:
  using Key = Eigen::Matrix<std::int32_t, 3, 1>;

  /// Empties the set for keys anywhere (blocks), in O(1), keeping its memory.
  void clear() {
    dense_ = false;
    blocks_.clear();
    masks_.clear();
    last_ = kNoBlock;
    size_ = 0;
  }

  /// Empties the set for keys inside the box [min, max] (inclusive; keys outside it must not
  /// be inserted while dense): dense when the box has at most max_dense_words 64-bit words,
  /// which are then cleared; blocks (clear()) otherwise.
  void reset(const Key& min, const Key& max, std::size_t max_dense_words) {
    const Eigen::Matrix<std::int64_t, 3, 1> extent =
        (max.cast<std::int64_t>() - min.cast<std::int64_t>()).array() + 1;
    if ((extent.array() <= 0).any()) return clear();
    const double voxels = static_cast<double>(extent[0]) * static_cast<double>(extent[1]) *
                          static_cast<double>(extent[2]);
    if (voxels > 64.0 * static_cast<double>(max_dense_words) || voxels >= 0x1p31) return clear();
    dense_ = true;
    origin_ = min;
    stride_y_ = static_cast<std::int32_t>(extent[0]);
    stride_z_ = static_cast<std::int32_t>(extent[0] * extent[1]);
    const auto words = static_cast<std::size_t>((extent[0] * extent[1] * extent[2] + 63) / 64);
    if (bits_.size() < words) bits_.resize(words);  // grows to the largest box, then reused
    std::fill(bits_.begin(), bits_.begin() + static_cast<std::ptrdiff_t>(words), 0);
    size_ = 0;
  }

  /// Marks `key`; true when it was not marked yet.
  /// Always inlined (GCC and Clang): it runs once per voxel a ray crosses, and out of line it
  /// took 2.3 of the 4.7 ms of bench_map_update's cloud (2.0 ms in all when inlined); the
  /// blocks are out of line.
  [[gnu::always_inline]] bool insert(const Key& key) {
    if (!dense_) return insertIntoBlocks(key);
    const std::int64_t i = denseIndex(key);
    std::uint64_t& word = bits_[static_cast<std::size_t>(i >> 6)];
    const std::uint64_t bit = std::uint64_t{1} << (i & 63);
    if ((word & bit) != 0) return false;
    word |= bit;
    ++size_;
    return true;
  }

  /// Unmarks `key` (a key of the box while dense); true when it was marked.
  bool erase(const Key& key) {
    std::uint64_t* word;
    std::uint64_t bit;
    if (dense_) {
      const std::int64_t i = denseIndex(key);
      word = &bits_[static_cast<std::size_t>(i >> 6)];
      bit = std::uint64_t{1} << (i & 63);
    } else {
      word = &blockMask(key);
      bit = bitOf(key);
    }
    if ((*word & bit) == 0) return false;
    *word &= ~bit;
    --size_;
    return true;
  }

  [[gnu::always_inline]] bool contains(const Key& key) const {
    if (dense_) {
      const std::int64_t i = denseIndex(key);
      return (bits_[static_cast<std::size_t>(i >> 6)] >> (i & 63) & 1) != 0;
    }
    const std::uint32_t b = blocks_.find(blockOf(key));
    return b != VoxelTable<Key>::kNone && (masks_[b] & bitOf(key)) != 0;
  }

  std::size_t size() const { return size_; }
  bool dense() const { return dense_; }

 private:
  static constexpr std::uint32_t kNoBlock = VoxelTable<Key>::kNone;

  std::int64_t denseIndex(const Key& key) const {
    return static_cast<std::int64_t>(key[0] - origin_[0]) +
           static_cast<std::int64_t>(stride_y_) * (key[1] - origin_[1]) +
           static_cast<std::int64_t>(stride_z_) * (key[2] - origin_[2]);
  }

  // Arithmetic shifts (C++20): floor division by 4, also for negative keys.
  static Key blockOf(const Key& key) { return Key(key[0] >> 2, key[1] >> 2, key[2] >> 2); }
  static std::uint64_t bitOf(const Key& key) {
    return std::uint64_t{1} << ((key[0] & 3) | ((key[1] & 3) << 2) | ((key[2] & 3) << 4));
  }

  bool insertIntoBlocks(const Key& key) {
    std::uint64_t& mask = blockMask(key);
    const std::uint64_t bit = bitOf(key);
    if ((mask & bit) != 0) return false;
    mask |= bit;
    ++size_;
    return true;
  }

  std::uint64_t& blockMask(const Key& key) {
    const Key block = blockOf(key);
    if (last_ == kNoBlock || block != last_block_) {
      const auto [b, inserted] = blocks_.insert(block, static_cast<std::uint32_t>(masks_.size()));
      if (inserted) masks_.push_back(0);
      last_ = b;
      last_block_ = block;
    }
    return masks_[last_];
  }

  bool dense_ = false;
  std::vector<std::uint64_t> bits_;  // dense: one bit per voxel of the box, x fastest
  Key origin_ = Key::Zero();         // dense: the box's min corner
  // 32-bit strides and count (the box is under 2^31 voxels): a 64-bit integer member could
  // alias the 64-bit words written per mark, and the compiler would reload it on every mark.
  std::int32_t stride_y_ = 0, stride_z_ = 0;
  VoxelTable<Key> blocks_;            // blocks: block key -> index into masks_
  std::vector<std::uint64_t> masks_;  // blocks: one bit per voxel of a block
  Key last_block_ = Key::Zero();      // blocks: the block of the previous insert
  std::uint32_t last_ = kNoBlock;     // blocks: its index into masks_
  std::uint32_t size_ = 0;
};

}  // namespace drl
