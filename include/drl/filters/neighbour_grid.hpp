#pragma once
// Neighbour search for the 3D filters (outlier removal, normal estimation) and the surfel map:
// points bucketed in a uniform grid of cubic cells, cells found through the open-addressing
// VoxelTable and stored contiguously (counting sort), so a query scans a few short runs of memory.
//
// Why not drl::KdTree3: it answers the single nearest neighbour only, and these filters need
// k nearest and radius queries on 200 000-point depth frames where a grid sized to the point
// spacing is both simpler and faster (build O(n), no recursion). Every buffer is kept between
// builds, so a warm grid rebuilt for each frame does not allocate.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/finite_bounds.hpp"
#include "drl/core/voxel_table.hpp"

namespace drl {

class NeighbourGrid {
 public:
  using Vec = Eigen::Vector3f;
  /// (squared distance, index into the input of build()).
  using Neighbour = std::pair<float, std::uint32_t>;

  /// Buckets `points` in cells of edge `cell`. Non-finite points (and points beyond 1e9 cells
  /// from the origin, which int32 cell indices cannot address) are left out of every query.
  void build(const std::vector<Vec>& points, float cell) {
    if (!(cell > 0.0f) || !std::isfinite(cell)) throw Error("NeighbourGrid: cell must be > 0");
    if (points.size() >= std::numeric_limits<std::uint32_t>::max()) {
      throw Error("NeighbourGrid: too many points");
    }
    cell_ = cell;
    inv_cell_ = 1.0f / cell;
    const std::size_t n = points.size();
    table_.clear();
    table_.reserve(n);
    cell_count_.clear();
    cell_keys_.clear();
    point_cell_.resize(n);
    lo_ = Key{std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::max(),
              std::numeric_limits<std::int32_t>::max()};
    hi_ = Key{std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::min(),
              std::numeric_limits<std::int32_t>::min()};
    for (std::size_t i = 0; i < n; ++i) {
      Key k;
      if (!keyOf(points[i], k)) {
        point_cell_[i] = kNone;
        continue;
      }
      for (int d = 0; d < 3; ++d) {
        lo_[d] = std::min(lo_[d], k[d]);
        hi_[d] = std::max(hi_[d], k[d]);
      }
      point_cell_[i] = insert(k);
    }
    // Counting sort: cell_begin_[c] .. cell_begin_[c + 1] holds the points of cell c.
    const std::size_t cells = cell_count_.size();
    cell_begin_.assign(cells + 1, 0);
    for (std::size_t c = 0; c < cells; ++c) cell_begin_[c + 1] = cell_begin_[c] + cell_count_[c];
    fill_.assign(cell_begin_.begin(), cell_begin_.end() - 1);
    const std::size_t valid = cell_begin_[cells];
    sorted_.resize(valid);
    sorted_index_.resize(valid);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t c = point_cell_[i];
      if (c == kNone) continue;
      const std::uint32_t pos = fill_[c]++;
      sorted_[pos] = points[i];
      sorted_index_[pos] = static_cast<std::uint32_t>(i);
    }
  }

  /// Cell edge for k-nearest queries: about 1.6 times the typical distance to the k-th
  /// neighbour, so the k nearest of nearly every point lie within the 3 x 3 x 3 block of
  /// cells around it (what forEachKnn needs to skip its fallback). Measured, not modelled: a
  /// trial grid is built and the k-th neighbour distance of up to 256 sample points is taken
  /// (their median), so surfaces, thick noisy surfaces and volumes all get the right size.
  /// Leaves the grid built with the returned size.
  float suggestCellSize(const std::vector<Vec>& points, std::size_t k) {
    const FiniteBounds<Vec> box = finiteBounds(points);
    const std::size_t n = box.finite;
    if (n < 2 || k == 0) {
      build(points, 1.0f);
      return 1.0f;
    }
    const Vec ext = (box.hi - box.lo).cwiseMax(Vec::Constant(1e-6f));
    // Trial: the spacing of the points spread over the largest face of the bounding box,
    // scaled to hold about k per cell.
    std::array<float, 3> e = {ext.x(), ext.y(), ext.z()};
    std::sort(e.begin(), e.end());
    const float trial = std::max(
        std::sqrt(e[1] * e[2] * static_cast<float>(k) / static_cast<float>(n)), 1e-6f * e[2]);
    build(points, trial);
    sample_.clear();
    const std::size_t step = std::max<std::size_t>(1, points.size() / 256);
    for (std::size_t i = 0; i < points.size(); i += step) {
      if (!points[i].allFinite()) continue;
      knn(points[i], k, scratch_, static_cast<std::int64_t>(i));
      if (!scratch_.empty()) sample_.push_back(std::sqrt(scratch_.back().first));
    }
    if (sample_.empty()) return trial;
    std::nth_element(sample_.begin(),
                     sample_.begin() + static_cast<std::ptrdiff_t>(sample_.size() / 2),
                     sample_.end());
    const float s = std::max(1.6f * sample_[sample_.size() / 2], 1e-6f * e[2]);
    build(points, s);
    return s;
  }

  float cellSize() const { return cell_; }
  std::size_t size() const { return sorted_.size(); }

  /// Calls f(index, squared_distance) for every point within `radius` of q (q itself included
  /// when it is one of the points).
  template <class F>
  void forEachInRadius(const Vec& q, float radius, F&& f) const {
    Key c;
    if (sorted_.empty() || !keyOf(q, c)) return;
    const float r2 = radius * radius;
    const auto reach = static_cast<std::int32_t>(std::ceil(radius * inv_cell_));
    Key a, b;
    for (int d = 0; d < 3; ++d) {
      a[d] = std::max(c[d] - reach, lo_[d]);
      b[d] = std::min(c[d] + reach, hi_[d]);
    }
    for (std::int32_t x = a[0]; x <= b[0]; ++x) {
      for (std::int32_t y = a[1]; y <= b[1]; ++y) {
        for (std::int32_t z = a[2]; z <= b[2]; ++z) {
          const std::uint32_t cell = find(Key{x, y, z});
          if (cell == kNone) continue;
          for (std::uint32_t i = cell_begin_[cell]; i < cell_begin_[cell + 1]; ++i) {
            const float d2 = (sorted_[i] - q).squaredNorm();
            if (d2 <= r2) f(sorted_index_[i], d2);
          }
        }
      }
    }
  }

  /// For every valid point i of the last build: f(i, neighbours) with its k nearest other
  /// points within max_radius, nearest first (as knn(points[i], k, out, i, max_radius)).
  /// Works cell by cell: the 27 cells around a cell are looked up once for all of its points,
  /// and only a point whose k-th neighbour might lie beyond them falls back to knn(). On a
  /// 200 000-point frame the hash table no longer fits in cache, and the lookups, not the
  /// distances, are what costs; this takes several times fewer of them.
  template <class F>
  void forEachKnn(std::size_t k, std::vector<Neighbour>& out, F&& f,
                  float max_radius = std::numeric_limits<float>::infinity()) const {
    const float max_r2 = max_radius * max_radius;
    std::array<std::uint32_t, 27> lo_pos{}, hi_pos{};
    for (std::size_t cell = 0; cell + 1 < cell_begin_.size(); ++cell) {
      const Key& c = cell_keys_[cell];
      std::size_t ranges = 0;
      for (std::int32_t x = c[0] - 1; x <= c[0] + 1; ++x) {
        for (std::int32_t y = c[1] - 1; y <= c[1] + 1; ++y) {
          for (std::int32_t z = c[2] - 1; z <= c[2] + 1; ++z) {
            const std::uint32_t nb = find(Key{x, y, z});
            if (nb == kNone) continue;
            lo_pos[ranges] = cell_begin_[nb];
            hi_pos[ranges] = cell_begin_[nb + 1];
            ++ranges;
          }
        }
      }
      for (std::uint32_t pos = cell_begin_[cell]; pos < cell_begin_[cell + 1]; ++pos) {
        const Vec& q = sorted_[pos];
        const std::uint32_t self = sorted_index_[pos];
        out.clear();
        if (k > 0) {
          for (std::size_t r = 0; r < ranges; ++r) {
            for (std::uint32_t i = lo_pos[r]; i < hi_pos[r]; ++i) {
              if (i == pos) continue;
              const float d2 = (sorted_[i] - q).squaredNorm();
              if (d2 > max_r2) continue;
              insertSorted(out, k, d2, sorted_index_[i]);
            }
          }
        }
        // Points outside the block are at least one cell plus the distance to the nearest
        // face of q's cell away.
        float margin = std::numeric_limits<float>::max();
        for (int d = 0; d < 3; ++d) {
          const float t = q[d] * inv_cell_ - static_cast<float>(c[d]);
          margin = std::min(margin, std::min(t, 1.0f - t) * cell_);
        }
        const float bound = cell_ + std::max(margin, 0.0f);
        const bool complete =
            (out.size() == k && out.back().first <= bound * bound) || bound * bound >= max_r2;
        if (!complete) knn(q, k, out, self, max_radius);
        f(self, static_cast<const std::vector<Neighbour>&>(out));
      }
    }
  }

  /// The k nearest points to q within max_radius, nearest first, into `out` (fewer when the
  /// grid holds fewer). `skip` is left out (pass the query's own index, or -1).
  void knn(const Vec& q, std::size_t k, std::vector<Neighbour>& out, std::int64_t skip = -1,
           float max_radius = std::numeric_limits<float>::infinity()) const {
    out.clear();
    Key c;
    if (k == 0 || sorted_.empty() || !keyOf(q, c)) return;
    const float max_r2 = max_radius * max_radius;
    // Distance from q to the faces of its own cell: a point in a cell of Chebyshev ring R + 1
    // is at least R * cell + margin away.
    float margin = std::numeric_limits<float>::max();
    for (int d = 0; d < 3; ++d) {
      const float t = q[d] * inv_cell_ - static_cast<float>(c[d]);
      margin = std::min(margin, std::min(t, 1.0f - t) * cell_);
    }
    margin = std::max(margin, 0.0f);
    std::int32_t max_ring = 0;
    for (int d = 0; d < 3; ++d) {
      max_ring = std::max({max_ring, c[d] - lo_[d], hi_[d] - c[d]});
    }
    for (std::int32_t ring = 0; ring <= max_ring; ++ring) {
      visitRing(c, ring, [&](std::uint32_t cell) {
        for (std::uint32_t i = cell_begin_[cell]; i < cell_begin_[cell + 1]; ++i) {
          if (static_cast<std::int64_t>(sorted_index_[i]) == skip) continue;
          const float d2 = (sorted_[i] - q).squaredNorm();
          if (d2 > max_r2) continue;
          insertSorted(out, k, d2, sorted_index_[i]);
        }
      });
      const float bound = static_cast<float>(ring) * cell_ + margin;
      if (bound * bound > max_r2) break;
      if (out.size() == k && out.back().first <= bound * bound) break;
    }
  }

 private:
  using Key = Eigen::Matrix<std::int32_t, 3, 1>;
  static constexpr std::uint32_t kNone = VoxelTable<Key>::kNone;

  /// Insertion into the sorted list of the k best: k is small (tens), so this beats a heap.
  static void insertSorted(std::vector<Neighbour>& out, std::size_t k, float d2,
                           std::uint32_t index) {
    if (out.size() == k && d2 >= out.back().first) return;
    if (out.size() < k) out.emplace_back(d2, index);
    std::size_t j = out.size() - 1;
    while (j > 0 && out[j - 1].first > d2) {
      out[j] = out[j - 1];
      --j;
    }
    out[j] = Neighbour(d2, index);
  }

  bool keyOf(const Vec& p, Key& k) const {
    for (int d = 0; d < 3; ++d) {
      const float v = std::floor(p[d] * inv_cell_);
      if (!(std::abs(v) < 1e9f)) return false;  // also false for NaN
      k[d] = static_cast<std::int32_t>(v);
    }
    return true;
  }

  std::uint32_t insert(const Key& k) {
    const auto [cell, inserted] = table_.insert(k, static_cast<std::uint32_t>(cell_count_.size()));
    if (inserted) {
      cell_count_.push_back(1);
      cell_keys_.push_back(k);
    } else {
      ++cell_count_[cell];
    }
    return cell;
  }

  std::uint32_t find(const Key& k) const { return table_.find(k); }

  /// Visits the occupied cells whose Chebyshev distance from c is exactly `ring`.
  template <class F>
  void visitRing(const Key& c, std::int32_t ring, F&& f) const {
    for (std::int32_t dx = -ring; dx <= ring; ++dx) {
      const std::int32_t x = c[0] + dx;
      if (x < lo_[0] || x > hi_[0]) continue;
      for (std::int32_t dy = -ring; dy <= ring; ++dy) {
        const std::int32_t y = c[1] + dy;
        if (y < lo_[1] || y > hi_[1]) continue;
        const bool face = std::abs(dx) == ring || std::abs(dy) == ring;
        // Inside the shell only the two z faces belong to the ring.
        const std::int32_t step = face ? 1 : std::max(1, 2 * ring);
        for (std::int32_t dz = -ring; dz <= ring; dz += step) {
          const std::int32_t z = c[2] + dz;
          if (z < lo_[2] || z > hi_[2]) continue;
          const std::uint32_t cell = find(Key{x, y, z});
          if (cell != kNone) f(cell);
        }
      }
    }
  }

  float cell_ = 1.0f;
  float inv_cell_ = 1.0f;
  Key lo_ = Key::Zero(), hi_ = Key::Zero();
  VoxelTable<Key> table_;  // cell -> cell number (first-seen order)
  std::vector<std::uint32_t> cell_count_;
  std::vector<Key> cell_keys_;
  std::vector<std::uint32_t> cell_begin_;
  std::vector<std::uint32_t> fill_;
  std::vector<std::uint32_t> point_cell_;
  std::vector<Vec> sorted_;
  std::vector<std::uint32_t> sorted_index_;
  std::vector<float> sample_;       // suggestCellSize
  std::vector<Neighbour> scratch_;  // suggestCellSize
};

}  // namespace drl
