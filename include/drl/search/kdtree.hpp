#pragma once
// A static kd-tree over 2D or 3D points for bounded nearest-neighbour queries. Built once;
// queries are allocation-free and iterative-recursive with pruning by the current best
// distance, starting from the query's max distance (so far-away subtrees are never visited).
// Unlike PCL's FLANN-backed tree, a query is a plain function call: no OpenMP region per query.
// Also answers bounded k-nearest-neighbour queries (GICP's covariances). Every build() draws a
// new process-wide revision number: a copy of a tree keeps it (same content), a rebuilt or any
// other tree has another, so caches of per-map data key on it in O(1).

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include "drl/search/nearest.hpp"

namespace drl {

template <int Dim>
class KdTree {
  static_assert(Dim == 2 || Dim == 3, "KdTree: 2D or 3D points");

 public:
  using Vec = Eigen::Matrix<float, Dim, 1>;
  static constexpr std::int32_t kLeafSize = 8;
  struct Neighbour {
    float squared_distance;
    std::int32_t index;
    bool operator<(const Neighbour& o) const { return squared_distance < o.squared_distance; }
  };

  /// Storage is reused by successive builds (nothing allocates once it has grown).
  void build(const std::vector<Vec>& points, float max_distance) {
    revision_ = detail::nextSearchRevision();
    points_.assign(points.begin(), points.end());
    max_distance_ = max_distance;
    order_.resize(points_.size());
    std::iota(order_.begin(), order_.end(), 0);
    nodes_.clear();
    nodes_.reserve(2 * points_.size() / kLeafSize + 2);
    if (!points_.empty()) buildNode(0, static_cast<std::int32_t>(points_.size()));
    // Store points in tree order so leaves scan contiguous memory.
    sorted_.resize(points_.size());
    for (std::size_t i = 0; i < order_.size(); ++i) sorted_[i] = points_[order_[i]];
  }

  float maxDistance() const { return max_distance_; }
  std::size_t size() const { return points_.size(); }
  /// Drawn anew by every build() (0 before the first).
  std::uint64_t revision() const { return revision_; }
  /// Point i as given to build().
  const Vec& point(std::int32_t i) const { return points_[static_cast<std::size_t>(i)]; }

  Nearest nearest(const Vec& q) const { return nearest(q, max_distance_); }

  Nearest nearest(const Vec& q, float max_distance) const {
    Nearest best;
    best.squared_distance = max_distance * max_distance;
    if (nodes_.empty()) return best;
    search(0, q, best);
    if (best.index >= 0) best.index = order_[static_cast<std::size_t>(best.index)];
    return best;
  }

  /// Up to k nearest points within max_distance of q, as a max-heap (unordered); indices into
  /// the points given to build().
  void knn(const Vec& q, int k, float max_distance, std::vector<Neighbour>& out) const {
    out.clear();
    if (nodes_.empty() || k <= 0) return;
    searchKnn(0, q, static_cast<std::size_t>(k), max_distance * max_distance, out);
    for (Neighbour& n : out) n.index = order_[static_cast<std::size_t>(n.index)];
  }

 private:
  struct Node {
    std::int32_t begin, end;  // range in order_ (leaf) ...
    std::int32_t left = -1, right = -1;
    std::int32_t axis = -1;  // -1 for leaves
    float split = 0.0f;
  };

  std::int32_t buildNode(std::int32_t begin, std::int32_t end) {
    const auto id = static_cast<std::int32_t>(nodes_.size());
    nodes_.push_back(Node{begin, end});
    if (end - begin <= kLeafSize) return id;
    Vec lo = Vec::Constant(std::numeric_limits<float>::max());
    Vec hi = Vec::Constant(std::numeric_limits<float>::lowest());
    for (std::int32_t i = begin; i < end; ++i) {
      lo = lo.cwiseMin(points_[order_[i]]);
      hi = hi.cwiseMax(points_[order_[i]]);
    }
    int axis;
    (hi - lo).maxCoeff(&axis);
    const std::int32_t mid = begin + (end - begin) / 2;
    std::nth_element(
        order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
        [&](std::int32_t a, std::int32_t b) { return points_[a][axis] < points_[b][axis]; });
    const float split = points_[order_[mid]][axis];
    const std::int32_t left = buildNode(begin, mid);
    const std::int32_t right = buildNode(mid, end);
    Node& n = nodes_[id];
    n.axis = axis;
    n.split = split;
    n.left = left;
    n.right = right;
    return id;
  }

  void search(std::int32_t id, const Vec& q, Nearest& best) const {
    const Node& n = nodes_[id];
    if (n.axis < 0) {
      for (std::int32_t i = n.begin; i < n.end; ++i) {
        const float d = detail::squaredDistance(sorted_[i], q);
        if (d < best.squared_distance) {
          best.squared_distance = d;
          best.index = i;
        }
      }
      return;
    }
    const float diff = q[n.axis] - n.split;
    const std::int32_t near = diff < 0.0f ? n.left : n.right;
    const std::int32_t far = diff < 0.0f ? n.right : n.left;
    search(near, q, best);
    if (diff * diff < best.squared_distance) search(far, q, best);
  }

  void searchKnn(std::int32_t id, const Vec& q, std::size_t k, float max_sq,
                 std::vector<Neighbour>& heap) const {
    const Node& n = nodes_[id];
    if (n.axis < 0) {
      for (std::int32_t i = n.begin; i < n.end; ++i) {
        const float d = detail::squaredDistance(sorted_[i], q);
        if (d > max_sq) continue;
        if (heap.size() < k) {
          heap.push_back({d, i});
          std::push_heap(heap.begin(), heap.end());
        } else if (d < heap.front().squared_distance) {
          std::pop_heap(heap.begin(), heap.end());
          heap.back() = {d, i};
          std::push_heap(heap.begin(), heap.end());
        }
      }
      return;
    }
    const float diff = q[n.axis] - n.split;
    const std::int32_t near = diff < 0.0f ? n.left : n.right;
    const std::int32_t far = diff < 0.0f ? n.right : n.left;
    searchKnn(near, q, k, max_sq, heap);
    const float bound = heap.size() < k ? max_sq : heap.front().squared_distance;
    if (diff * diff < bound) searchKnn(far, q, k, max_sq, heap);
  }

  std::vector<Vec> points_;
  std::vector<Vec> sorted_;
  std::vector<std::int32_t> order_;
  std::vector<Node> nodes_;
  float max_distance_ = 1.0f;
  std::uint64_t revision_ = 0;
};

using KdTree2 = KdTree<2>;
using KdTree3 = KdTree<3>;

}  // namespace drl
