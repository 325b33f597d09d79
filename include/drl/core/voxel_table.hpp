#pragma once
// The one open-addressing hash table from a voxel key (integer voxel coordinates, or a packed
// 64-bit key) to a dense index, shared by every voxel structure: the voxel-grid filter, the
// 6 DoF preprocessor's voxel pass, the neighbour grid of the 3D filters and the block table of
// VoxelHash3 (and through it NDT's cell table).
//
// Linear probing in a power-of-two table kept at most half full: an expected 1.5 probes per
// hit and 2.5 per miss (Knuth, TAOCP vol. 3, section 6.4, linear probing at load 1/2), and the
// probes of one lookup walk consecutive slots, which is what makes it faster than chaining.
// Each slot holds key, value and a generation stamp together, so a probe reads one slot.
//
// Why generation stamps: a table reused for every scan is emptied in O(1) by clear() (a new
// generation; slots of older generations count as empty), so once it has grown to a scan's
// voxel count, filtering further scans neither clears memory nor allocates.
// Why backward-shift deletion (Knuth's Algorithm R, 6.4): erase() leaves no tombstones, so a
// map updated in place (voxels inserted and evicted as the robot moves) keeps the probe cost
// of a freshly built table.
//
// Values are dense indices chosen by the caller (typically the insertion order), so what a
// user computes from them never depends on the hash function or the table capacity.

#include <Eigen/Core>
#include <bit>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

namespace drl {

/// Hash of a voxel key: an Eigen vector of integer voxel coordinates (up to 3) or one packed
/// 64-bit key. Multiplicative (Fibonacci) hashing, Knuth, TAOCP vol. 3, 6.4: each coordinate
/// times its own large odd constant (the first is 2^64 / golden ratio), combined by xor; the
/// table takes the top bits of the product, which spread the regular lattice of voxel keys
/// (neighbours differing by 1) evenly over the slots at the cost of one multiply per axis.
struct VoxelKeyHash {
  template <class Key>
  std::uint64_t operator()(const Key& key) const {
    constexpr std::uint64_t kOdd[3] = {0x9E3779B97F4A7C15ull, 0xC2B2AE3D27D4EB4Full,
                                       0x165667B19E3779F9ull};
    if constexpr (std::is_integral_v<Key>) {
      return static_cast<std::uint64_t>(key) * kOdd[0];
    } else {
      static_assert(Key::SizeAtCompileTime >= 1 && Key::SizeAtCompileTime <= 3,
                    "VoxelKeyHash: a voxel key has 1 to 3 integer coordinates");
      std::uint64_t h = 0;
      for (int d = 0; d < Key::SizeAtCompileTime; ++d) {
        h ^= static_cast<std::uint64_t>(key[d]) * kOdd[d];
      }
      return h;
    }
  }
};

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

}  // namespace detail

template <class Key, class Hash = VoxelKeyHash>
class VoxelTable {
 public:
  using Value = std::uint32_t;
  static constexpr Value kNone = std::numeric_limits<Value>::max();

  /// Empties the table in O(1), keeping its capacity.
  void clear() {
    size_ = 0;
    if (++generation_ == 0) {  // wrapped: clear the stamps once every 2^32 clears
      for (Slot& s : slots_) s.generation = 0;
      generation_ = 1;
    }
  }

  /// Room for n keys without growing (at most half full).
  void reserve(std::size_t n) {
    std::size_t capacity = 16;
    while (capacity < 2 * n) capacity <<= 1;
    if (capacity > slots_.size()) rehash(capacity);
  }

  /// The value stored for `key`, or kNone.
  Value find(const Key& key) const {
    if (slots_.empty()) return kNone;
    for (std::size_t s = slotOf(key);; s = (s + 1) & mask_) {
      const Slot& slot = slots_[s];
      if (slot.generation != generation_) return kNone;
      if (slot.key == key) return slot.value;
    }
  }

  /// Inserts `key` with `value` when it is new: (value, true); otherwise leaves the table as
  /// it is and returns (stored value, false). Grows (doubling) before passing half full.
  [[gnu::always_inline]] std::pair<Value, bool> insert(const Key& key, Value value) {
    if (2 * (size_ + 1) > slots_.size()) [[unlikely]]
      grow();
    for (std::size_t s = slotOf(key);; s = (s + 1) & mask_) {
      Slot& slot = slots_[s];
      if (slot.generation != generation_) {
        slot.generation = generation_;
        slot.key = key;
        slot.value = value;
        ++size_;
        return {value, true};
      }
      if (slot.key == key) return {slot.value, false};
    }
  }

  /// Removes `key`; false when it was not there. Backward-shift deletion: every later slot of
  /// the probe run whose home slot is not cyclically within (hole, slot] moves into the hole,
  /// so every remaining key stays reachable from its home slot without tombstones.
  bool erase(const Key& key) {
    if (slots_.empty()) return false;
    std::size_t hole = slotOf(key);
    for (;; hole = (hole + 1) & mask_) {
      if (slots_[hole].generation != generation_) return false;
      if (slots_[hole].key == key) break;
    }
    for (std::size_t s = (hole + 1) & mask_; slots_[s].generation == generation_;
         s = (s + 1) & mask_) {
      const std::size_t home = slotOf(slots_[s].key);
      // Distance travelled from home to s versus from home to the hole (both cyclic).
      if (((s - home) & mask_) >= ((s - hole) & mask_)) {
        slots_[hole] = slots_[s];
        hole = s;
      }
    }
    slots_[hole].generation = 0;  // never a current generation
    --size_;
    return true;
  }

  /// Calls f(key, value) for every stored key (in slot order).
  template <class F>
  void forEach(F&& f) const {
    for (const Slot& s : slots_) {
      if (s.generation == generation_) f(s.key, s.value);
    }
  }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::size_t capacity() const { return slots_.size(); }
  std::size_t memoryBytes() const { return slots_.size() * sizeof(Slot); }

 private:
  struct Slot {
    Key key{};
    Value value = 0;
    std::uint32_t generation = 0;  // current generation = occupied
  };

  /// The top log2(capacity) bits of the hash (see VoxelKeyHash).
  std::size_t slotOf(const Key& key) const {
    return static_cast<std::size_t>(Hash{}(key) >> shift_);
  }

  // Out of line and cold, so that insert() stays small enough to be inlined into the per-point
  // loops that call it (a call there spills every vector register the loop keeps live).
  [[gnu::noinline, gnu::cold]] void grow() { rehash(slots_.empty() ? 16 : 2 * slots_.size()); }

  void rehash(std::size_t capacity) {
    std::vector<Slot> old(capacity);
    old.swap(slots_);
    const std::uint32_t old_generation = generation_;
    mask_ = capacity - 1;
    shift_ = 64 - std::countr_zero(capacity);
    generation_ = 1;
    size_ = 0;
    for (const Slot& s : old) {
      if (s.generation == old_generation) insert(s.key, s.value);
    }
  }

  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  int shift_ = 63;  // 64 - log2(capacity)
  std::size_t size_ = 0;
  std::uint32_t generation_ = 1;
};

}  // namespace drl
