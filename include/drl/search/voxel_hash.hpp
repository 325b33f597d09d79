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
// site that is not its nearest. A map that changes (drl/mapping/) is updated in place by
// insert() and remove(): blocks are allocated around a new point and the wavefront of
// drl/search/dynamic_brushfire.hpp runs over the voxels whose nearest point changes only.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/floor_to_int.hpp"
#include "drl/core/voxel_table.hpp"
#include "drl/search/dynamic_brushfire.hpp"
#include "drl/search/kdtree.hpp"
#include "drl/search/nearest.hpp"

namespace drl {

namespace detail {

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
    revision_ = detail::nextSearchRevision();
    blocks_.clear();
    cells_.clear();
    block_keys_.clear();
    site_boxes_.assign(points_.size(), SiteBox{});
    if (points_.empty()) return;

    for (const Vec& p : points_) allocateBlocksAround(p);
    const float reach = this->reach();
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
        const std::int32_t k = tree.nearest(centre).index;
        cells_[b * kBlockVoxels + static_cast<std::size_t>(local)] = k;
        if (k >= 0) site_boxes_[static_cast<std::size_t>(k)].add(ix, iy, iz);
      }
    }
  }

  std::size_t size() const { return points_.size(); }
  const std::vector<Vec>& points() const { return points_; }
  /// Changes at every build, insert and remove (see detail::MapKey).
  std::uint64_t revision() const { return revision_; }

  /// Adds map point `p` as index size(): allocates the blocks within reach of it and updates
  /// the voxels it is now nearest to. Throws on a non-finite point or one beyond the key
  /// range (the map is unchanged).
  void insert(const Vec& p) {
    if (!p.allFinite()) throw Error("voxel hash: cannot insert a non-finite point");
    if (blocks_.size() == 0) inv_resolution_ = 1.0f / resolution;  // never built
    allocateBlocksAround(p);
    cells_.resize(block_keys_.size() * static_cast<std::size_t>(kBlockVoxels), -1);
    site_boxes_.emplace_back();
    Cells g{*this};
    detail::appendSite(g, points_, p, scratch_);
    revision_ = detail::nextSearchRevision();
  }

  /// Removes map point k; the last point takes index k (as in ReferenceMap::removePoint).
  /// Blocks stay allocated (a point seen once is likely to be seen there again).
  void remove(std::int32_t k) {
    Cells g{*this};
    detail::removeSiteMovingLast(g, points_, k, scratch_, "voxel hash");
    site_boxes_.resize(points_.size());  // the last point's box went to k with its cells
    revision_ = detail::nextSearchRevision();
  }

  /// Moves map point k to `p` and re-assigns the voxels around its old and new places (as
  /// remove(k) then insert(p) would, but k keeps its index). Throws on a non-finite point, one
  /// beyond the key range or no point k (the map is unchanged).
  void move(std::int32_t k, const Vec& p) {
    detail::checkMove(points_, k, p, "voxel hash");
    allocateBlocksAround(p);
    cells_.resize(block_keys_.size() * static_cast<std::size_t>(kBlockVoxels), -1);
    Cells g{*this};
    detail::moveSite(g, points_, k, p, scratch_, "voxel hash");
    revision_ = detail::nextSearchRevision();
  }

  /// Moves map point k to `p` without re-assigning voxels: each voxel keeps the point it was
  /// nearest to, and queries measure the exact distance to where the point is now. For the
  /// small moves of a point refined by averaging (drl/mapping/point_integration.hpp, which
  /// moves it with move() once it has gone further): a query can then miss a nearer point by
  /// at most twice the move, of the order of the hash's own quantisation.
  void nudge(std::int32_t k, const Vec& p) {
    detail::checkMove(points_, k, p, "voxel hash");
    points_[static_cast<std::size_t>(k)] = p;
    revision_ = detail::nextSearchRevision();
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

  /// What build() computed besides the cells, for a cache file (drl/pipeline/map_cache.hpp).
  struct Geometry {
    float resolution = 0.0f, max_distance = 0.0f;
  };
  using BlockCoordinates = std::array<std::int32_t, 3>;
  Geometry geometry() const { return {resolution, max_distance_}; }
  /// Block coordinates in allocation order; block b's voxels are cells()[b * 512, (b + 1) * 512).
  std::vector<BlockCoordinates> blockCoordinates() const {
    std::vector<BlockCoordinates> out;
    out.reserve(block_keys_.size());
    for (const BlockCoord& b : block_keys_) out.push_back({b.x, b.y, b.z});
    return out;
  }
  /// Per voxel the index of its nearest map point, or -1.
  const std::vector<std::int32_t>& cells() const { return cells_; }

  /// The hash as build(points, g.max_distance) made it, from a cache: O(voxels) to check and
  /// O(blocks) to re-hash, no nearest-neighbour queries. Throws drl::Error when the parts do
  /// not fit together (a damaged cache), the hash then left empty.
  void restore(std::vector<Vec> points, const Geometry& g,
               const std::vector<BlockCoordinates>& blocks, std::vector<std::int32_t> cells) {
    points_.clear();
    cells_.clear();
    blocks_.clear();
    block_keys_.clear();
    revision_ = detail::nextSearchRevision();
    const auto bad = [](const std::string& what) {
      return Error("voxel hash: cannot restore: " + what);
    };
    if (!(g.resolution > 0.0f && std::isfinite(g.resolution) && g.max_distance >= 0.0f &&
          std::isfinite(g.max_distance)))
      throw bad("non-finite or non-positive geometry");
    if (cells.size() != blocks.size() * static_cast<std::size_t>(kBlockVoxels))
      throw bad(std::to_string(cells.size()) + " voxels for " + std::to_string(blocks.size()) +
                " blocks");
    const auto n = static_cast<std::int32_t>(points.size());
    for (const std::int32_t k : cells)
      if (k < -1 || k >= n) throw bad("a voxel names map point " + std::to_string(k));
    for (const Vec& p : points)
      if (!p.allFinite()) throw bad("a non-finite map point");
    constexpr std::int32_t kLimit = detail::VoxelKey::kLimit;
    blocks_.reserve(blocks.size());
    block_keys_.reserve(blocks.size());
    for (const BlockCoordinates& b : blocks) {
      for (const std::int32_t c : b)
        if (c < -kLimit || c >= kLimit) throw bad("a block beyond the voxel key range");
      const auto next = static_cast<std::int32_t>(block_keys_.size());
      if (blocks_.insert(packBlock(b[0], b[1], b[2]), next) != next) {
        blocks_.clear();
        block_keys_.clear();
        throw bad("a block listed twice");
      }
      block_keys_.push_back({b[0], b[1], b[2]});
    }
    resolution = g.resolution;
    max_distance_ = g.max_distance;
    inv_resolution_ = 1.0f / resolution;
    points_ = std::move(points);
    cells_ = std::move(cells);
    site_boxes_.assign(points_.size(), SiteBox{});
    for (std::size_t c = 0; c < cells_.size(); ++c) {
      if (cells_[c] < 0) continue;
      std::int32_t v[3];
      Cells{*this}.voxel(c, v);
      site_boxes_[static_cast<std::size_t>(cells_[c])].add(v[0], v[1], v[2]);
    }
  }

  std::size_t blockCount() const { return blocks_.size(); }
  /// Allocated voxels (blocks * 512), including those left empty beyond the reach.
  std::size_t voxelCount() const { return cells_.size(); }
  /// Bytes held: voxel cells, hash table, the copy of the map points and their voxel bounds.
  std::size_t memoryBytes() const {
    return cells_.size() * sizeof(std::int32_t) + blocks_.memoryBytes() +
           block_keys_.size() * sizeof(BlockCoord) +
           points_.size() * (sizeof(Vec) + sizeof(SiteBox));
  }

 private:
  struct BlockCoord {
    std::int32_t x, y, z;
  };

  /// Voxel bounds that hold every voxel naming a point (a point's cells may be split, see
  /// drl/search/dynamic_brushfire.hpp), so that collecting them scans about as many voxels as
  /// the point owns rather than its whole reach (a 0.6 m box of 2 cm voxels is 27 000, a
  /// point of a dense map owns a few hundred). Grown at every assignment, never shrunk, and
  /// started again when all the point's voxels are taken (a move or a removal).
  struct SiteBox {
    static constexpr std::int32_t kLow = std::numeric_limits<std::int32_t>::min();
    static constexpr std::int32_t kHigh = std::numeric_limits<std::int32_t>::max();
    std::int32_t lo[3] = {kHigh, kHigh, kHigh}, hi[3] = {kLow, kLow, kLow};  // empty: lo > hi
    bool empty() const { return lo[0] > hi[0]; }
    void add(std::int32_t x, std::int32_t y, std::int32_t z) {
      lo[0] = std::min(lo[0], x), hi[0] = std::max(hi[0], x);
      lo[1] = std::min(lo[1], y), hi[1] = std::max(hi[1], y);
      lo[2] = std::min(lo[2], z), hi[2] = std::max(hi[2], z);
    }
  };

  static std::uint64_t packBlock(std::int32_t bx, std::int32_t by, std::int32_t bz) {
    return detail::VoxelKey::pack(bx, by, bz);
  }

  /// floor(p / resolution) per axis; false for non-finite points or keys out of range.
  bool voxelOf(const Vec& p, std::int32_t v[3]) const {
    constexpr float kMax = static_cast<float>(detail::VoxelKey::kLimit) * kBlockSide - 1.0f;
    for (int a = 0; a < 3; ++a) {
      const float f = p[a] * inv_resolution_;
      // floor(f) strictly inside (-kMax, kMax) (kMax is an integer), tested on f; also
      // rejects NaN.
      if (!(f >= 1.0f - kMax && f < kMax)) return false;
      v[a] = floorToInt(f);
    }
    return true;
  }

  /// A voxel must hold a point when any query inside it has a map point within max_distance:
  /// then the centre is within max_distance + half a voxel diagonal of that point.
  float reach() const { return max_distance_ + 0.5f * std::sqrt(3.0f) * resolution; }

  void allocateBlocksAround(const Vec& p) {
    if (!p.allFinite()) throw Error("voxel hash: the map has a non-finite point");
    const float r = reach();
    std::int32_t lo[3], hi[3];
    if (!voxelOf(p - Vec::Constant(r), lo) || !voxelOf(p + Vec::Constant(r), hi)) {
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

  /// The voxels as drl/search/dynamic_brushfire.hpp sees them: cell = block * 512 + local.
  struct Cells {
    using Vec = VoxelHash3::Vec;
    VoxelHash3& hash;
    static constexpr std::int32_t kMask = kBlockSide - 1;
    bool cellAt(std::int32_t x, std::int32_t y, std::int32_t z, std::size_t& cell) const {
      const std::int32_t block =
          hash.blocks_.find(packBlock(x >> kBlockBits, y >> kBlockBits, z >> kBlockBits));
      if (block < 0) return false;
      const std::int32_t local =
          (x & kMask) | ((y & kMask) << kBlockBits) | ((z & kMask) << (2 * kBlockBits));
      cell = static_cast<std::size_t>(block) * kBlockVoxels + static_cast<std::size_t>(local);
      return true;
    }
    void voxel(std::size_t cell, std::int32_t v[3]) const {
      const BlockCoord& b = hash.block_keys_[cell / kBlockVoxels];
      const auto local = static_cast<std::int32_t>(cell % kBlockVoxels);
      v[0] = b.x * kBlockSide + (local & kMask);
      v[1] = b.y * kBlockSide + ((local >> kBlockBits) & kMask);
      v[2] = b.z * kBlockSide + (local >> (2 * kBlockBits));
    }
    bool cellOf(const Vec& p, std::size_t& cell) const {
      std::int32_t v[3];
      return hash.voxelOf(p, v) && cellAt(v[0], v[1], v[2], cell);
    }
    /// The 26 neighbours in the same order as a loop over dz, dy, dx would give them. A voxel
    /// inside its block (6^3 of the 512) finds them by offset; one on the block's border looks
    /// up each neighbouring block it touches once, instead of one hash probe per neighbour (the
    /// wavefronts of insert, remove and move spend most of their time here).
    template <class F>
    void forNeighbours(std::size_t cell, F f) const {
      const std::size_t block = cell / kBlockVoxels;
      const auto local = static_cast<std::int32_t>(cell % kBlockVoxels);
      const std::int32_t l[3] = {local & kMask, (local >> kBlockBits) & kMask,
                                 local >> (2 * kBlockBits)};
      if (l[0] > 0 && l[0] < kMask && l[1] > 0 && l[1] < kMask && l[2] > 0 && l[2] < kMask) {
        for (std::int32_t dz = -1; dz <= 1; ++dz)
          for (std::int32_t dy = -1; dy <= 1; ++dy)
            for (std::int32_t dx = -1; dx <= 1; ++dx)
              if ((dx | dy | dz) != 0)
                f(static_cast<std::size_t>(static_cast<std::int64_t>(cell) + dx + dy * kBlockSide +
                                           dz * kBlockSide * kBlockSide));
        return;
      }
      const BlockCoord& b = hash.block_keys_[block];
      std::int32_t blocks[27];  // per block offset (dbx, dby, dbz) + 1: its number, -1 absent
      for (std::int32_t& n : blocks) n = -2;  // not looked up yet
      blocks[13] = static_cast<std::int32_t>(block);
      for (std::int32_t dz = -1; dz <= 1; ++dz)
        for (std::int32_t dy = -1; dy <= 1; ++dy)
          for (std::int32_t dx = -1; dx <= 1; ++dx) {
            if ((dx | dy | dz) == 0) continue;
            const std::int32_t x = l[0] + dx, y = l[1] + dy, z = l[2] + dz;
            const std::int32_t bx = x >> kBlockBits, by = y >> kBlockBits, bz = z >> kBlockBits;
            std::int32_t& n = blocks[(bz + 1) * 9 + (by + 1) * 3 + (bx + 1)];
            if (n == -2) n = hash.blocks_.find(packBlock(b.x + bx, b.y + by, b.z + bz));
            if (n < 0) continue;
            f(static_cast<std::size_t>(n) * kBlockVoxels +
              static_cast<std::size_t>((x & kMask) | ((y & kMask) << kBlockBits) |
                                       ((z & kMask) << (2 * kBlockBits))));
          }
    }
    /// Every allocated voxel within reach + one voxel of p (per axis), block by block in
    /// increasing voxel index within each block.
    template <class F>
    void forCellsWithinReach(const Vec& p, F f) const {
      const float r = hash.reach() + hash.resolution;
      std::int32_t lo[3], hi[3];
      if (!hash.voxelOf(p - Vec::Constant(r), lo) || !hash.voxelOf(p + Vec::Constant(r), hi))
        return;
      forCellsInBox(lo, hi, f);
    }
    /// Every allocated voxel that may name site k, in the order forCellsWithinReach gives them
    /// (its box lies within k's reach); the caller takes every voxel that does, so k's box
    /// starts empty again afterwards.
    template <class F>
    void takeCellsOfSite(std::int32_t k, F f) {
      SiteBox& box = hash.site_boxes_[static_cast<std::size_t>(k)];
      if (!box.empty()) forCellsInBox(box.lo, box.hi, f);
      box = SiteBox{};
    }
    /// The voxels of the box [lo, hi] (inclusive), block by block (one hash probe each) and
    /// in increasing voxel index within each block. Cutting the rows to a sphere visits fewer
    /// but costs more per row than it saves (measured).
    template <class F>
    void forCellsInBox(const std::int32_t lo[3], const std::int32_t hi[3], F f) const {
      for (std::int32_t bz = lo[2] >> kBlockBits; bz <= hi[2] >> kBlockBits; ++bz)
        for (std::int32_t by = lo[1] >> kBlockBits; by <= hi[1] >> kBlockBits; ++by)
          for (std::int32_t bx = lo[0] >> kBlockBits; bx <= hi[0] >> kBlockBits; ++bx) {
            const std::int32_t block = hash.blocks_.find(packBlock(bx, by, bz));
            if (block < 0) continue;
            const std::int32_t b[3] = {bx, by, bz};
            std::int32_t from[3], to[3];
            for (int a = 0; a < 3; ++a) {
              from[a] = std::max(lo[a] - b[a] * kBlockSide, 0);
              to[a] = std::min(hi[a] - b[a] * kBlockSide, kMask);
            }
            const std::size_t first = static_cast<std::size_t>(block) * kBlockVoxels;
            for (std::int32_t z = from[2]; z <= to[2]; ++z)
              for (std::int32_t y = from[1]; y <= to[1]; ++y)
                for (std::int32_t x = from[0]; x <= to[0]; ++x)
                  f(first +
                    static_cast<std::size_t>(x | (y << kBlockBits) | (z << (2 * kBlockBits))));
          }
    }
    std::int32_t site(std::size_t cell) const { return hash.cells_[cell]; }
    void setSite(std::size_t cell, std::int32_t k) {
      hash.cells_[cell] = k;
      if (k < 0) return;
      std::int32_t v[3];
      voxel(cell, v);
      hash.site_boxes_[static_cast<std::size_t>(k)].add(v[0], v[1], v[2]);
    }
    Vec centre(std::size_t cell) const {
      std::int32_t v[3];
      voxel(cell, v);
      return (Eigen::Array3f(static_cast<float>(v[0]), static_cast<float>(v[1]),
                             static_cast<float>(v[2])) +
              0.5f)
                 .matrix() *
             hash.resolution;
    }
    const Vec& sitePoint(std::int32_t k) const { return hash.points_[static_cast<std::size_t>(k)]; }
    float reachSquared() const { return hash.reach() * hash.reach(); }
  };

  std::vector<Vec> points_;
  std::vector<std::int32_t> cells_;     // kBlockVoxels per block, map point index or -1
  detail::VoxelKeyTable blocks_;        // block key -> block number
  std::vector<BlockCoord> block_keys_;  // block number -> block coordinates
  std::vector<SiteBox> site_boxes_;     // per map point
  detail::BrushfireScratch scratch_;
  std::uint64_t revision_ = 0;
  float max_distance_ = 1.0f;
  float inv_resolution_ = 20.0f;
};

}  // namespace drl
