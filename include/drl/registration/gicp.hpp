#pragma once
// Generalized ICP (Segal, Haehnel & Thrun, "Generalized-ICP", RSS 2009), plane-to-plane
// variant. Every point gets a covariance from its k nearest neighbours, regularised to a plane:
// eigenvalues replaced by (epsilon, 1, 1) along (normal, tangents) (Segal section III.B). A
// correspondence (nearest map point within range) contributes the Mahalanobis residual
//   e^T (C_q + R C_p R^T)^-1 e,  e = R p + t - q,
// minimised by Gauss-Newton on SE(3) with a left perturbation (one step per association, as
// fast_gicp does, instead of Segal's inner BFGS; the combined covariance is held fixed within a
// step).
//
// Split of the work: map covariances are computed once in prepare(map) (k-nearest neighbours
// over the map); source covariances in every align() with a kd-tree rebuilt on the source in
// reused buffers (the only per-call cost beyond ICP's; nothing allocates once the buffers have
// grown). align() is const but uses that mutable scratch: one Gicp must not align from two
// threads at once.
//
// Reported like the other 3D policies: rmse is the point-to-plane distance to the map point's
// plane (m) and information the point-to-plane information of the final iteration, whose
// eigenvalues also decide Degenerate; the GICP Hessian itself is not reported because Segal's
// unit covariances give it no physical scale.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/registration/icp_3d.hpp"
#include "drl/registration/registration_result.hpp"
#include "drl/registration/robust_kernel.hpp"
#include "drl/search/spatial_map.hpp"

namespace drl {

struct GicpConfig {
  float max_correspondence_distance = 0.3f;  // m (also bounded by the map search's range)
  int max_iterations = 50;
  double translation_epsilon = 1e-5;     // m
  double rotation_epsilon = 1e-5;        // rad
  double relative_error_epsilon = 1e-6;  // relative change of the mean Mahalanobis error
  double max_time = 0.1;                 // s of wall time
  std::uint32_t min_correspondences = 20;
  /// On the Euclidean correspondence distance (m).
  RobustKernel kernel{RobustKernelType::Huber, 0.05};
  int k_neighbours = 20;                // Segal et al. use 20
  float neighbour_radius = 0.5f;        // m, neighbours beyond are ignored
  int min_neighbours = 5;               // points with fewer neighbours get no covariance (skipped)
  double plane_epsilon = 1e-3;          // the regularised eigenvalue along the normal
  double min_information_ratio = 1e-2;  // as Icp3Config
};

namespace detail {

/// Static kd-tree answering bounded k-nearest-neighbour queries, with storage reused by
/// successive build() calls. Same layout as KdTree (median split on the widest axis, points
/// stored in tree order).
class KnnTree3 {
 public:
  using Vec = Eigen::Vector3f;
  struct Neighbour {
    float squared_distance;
    std::int32_t index;
    bool operator<(const Neighbour& o) const { return squared_distance < o.squared_distance; }
  };
  static constexpr std::int32_t kLeafSize = 8;

  void build(const std::vector<Vec>& points) {
    points_.assign(points.begin(), points.end());
    order_.resize(points_.size());
    std::iota(order_.begin(), order_.end(), 0);
    nodes_.clear();
    if (!points_.empty()) buildNode(0, static_cast<std::int32_t>(points_.size()));
    sorted_.resize(points_.size());
    for (std::size_t i = 0; i < order_.size(); ++i) sorted_[i] = points_[order_[i]];
  }

  /// Up to k nearest points within max_distance of q, as a max-heap (unordered).
  void knn(const Vec& q, int k, float max_distance, std::vector<Neighbour>& out) const {
    out.clear();
    if (nodes_.empty() || k <= 0) return;
    search(0, q, static_cast<std::size_t>(k), max_distance * max_distance, out);
    for (Neighbour& n : out) n.index = order_[static_cast<std::size_t>(n.index)];
  }

  const Vec& point(std::int32_t i) const { return points_[static_cast<std::size_t>(i)]; }

 private:
  struct Node {
    std::int32_t begin, end;
    std::int32_t left = -1, right = -1;
    std::int32_t axis = -1;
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

  void search(std::int32_t id, const Vec& q, std::size_t k, float max_sq,
              std::vector<Neighbour>& heap) const {
    const Node& n = nodes_[id];
    if (n.axis < 0) {
      for (std::int32_t i = n.begin; i < n.end; ++i) {
        const float d = (sorted_[i] - q).squaredNorm();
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
    search(near, q, k, max_sq, heap);
    const float bound = heap.size() < k ? max_sq : heap.front().squared_distance;
    if (diff * diff < bound) search(far, q, k, max_sq, heap);
  }

  std::vector<Vec> points_;
  std::vector<Vec> sorted_;
  std::vector<std::int32_t> order_;
  std::vector<Node> nodes_;
};

/// Plane-regularised covariance of each point's neighbourhood (Segal et al. 2009, III.B):
/// V diag(epsilon, 1, 1) V^T with V the eigenvectors of the sample covariance, normal V.col(0).
/// Points with fewer than min_neighbours get a zero covariance and a zero normal (invalid).
inline void planeCovariances(const std::vector<Eigen::Vector3f>& points, const KnnTree3& tree,
                             const GicpConfig& c, std::vector<Eigen::Matrix3f>& covariances,
                             std::vector<Eigen::Vector3f>& normals,
                             std::vector<KnnTree3::Neighbour>& scratch) {
  covariances.resize(points.size());
  normals.resize(points.size());
  const Eigen::Vector3d reg(c.plane_epsilon, 1.0, 1.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    tree.knn(points[i], c.k_neighbours, c.neighbour_radius, scratch);
    if (static_cast<int>(scratch.size()) < std::max(3, c.min_neighbours)) {
      covariances[i].setZero();
      normals[i].setZero();
      continue;
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& n : scratch) mean += tree.point(n.index).cast<double>();
    mean /= static_cast<double>(scratch.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const auto& n : scratch) {
      const Eigen::Vector3d d = tree.point(n.index).cast<double>() - mean;
      C.noalias() += d * d.transpose();
    }
    C /= static_cast<double>(scratch.size());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(C);
    const Eigen::Matrix3d& V = es.eigenvectors();  // eigenvalues ascending: col 0 = normal
    covariances[i] = (V * reg.asDiagonal() * V.transpose()).cast<float>();
    normals[i] = V.col(0).normalized().cast<float>();
  }
}

}  // namespace detail

class Gicp {
 public:
  static constexpr int kDof = 6;
  GicpConfig config;

  Gicp() = default;
  explicit Gicp(GicpConfig c) : config(c) {}

  /// Computes the map covariances (once per map; the Localizer calls it on setMap).
  template <class Search>
  void prepare(const SpatialMap<Search>& map) {
    detail::KnnTree3 tree;
    tree.build(map.points);
    detail::planeCovariances(map.points, tree, config, map_covariances_, map_normals_, neighbours_);
    prepared_ = detail::MapFingerprint(map.points);
    is_prepared_ = true;
  }

  /// Aligns `source` (sensor frame) to the prepared map starting from `guess`. Non-finite
  /// source points are skipped. Throws drl::Error when prepare(map) was not called for `map`.
  template <class Search>
  RegistrationResult align(const SpatialMap<Search>& map,
                           const std::vector<Eigen::Vector3f>& source, const Pose3& guess) const;

  /// Per-point map normals from the covariances (zero where undefined), after prepare().
  const std::vector<Eigen::Vector3f>& mapNormals() const { return map_normals_; }

 private:
  std::vector<Eigen::Matrix3f> map_covariances_;
  std::vector<Eigen::Vector3f> map_normals_;
  detail::MapFingerprint prepared_;
  bool is_prepared_ = false;
  // Per-call scratch, reused (see the header comment on threads).
  mutable std::vector<Eigen::Vector3f> source_;
  mutable std::vector<Eigen::Matrix3f> source_covariances_;
  mutable std::vector<Eigen::Vector3f> source_normals_;
  mutable detail::KnnTree3 source_tree_;
  mutable std::vector<detail::KnnTree3::Neighbour> neighbours_;
};

// ---------------------------------------------------------------------------------------------

template <class Search>
RegistrationResult Gicp::align(const SpatialMap<Search>& map,
                               const std::vector<Eigen::Vector3f>& source,
                               const Pose3& guess) const {
  using Clock = std::chrono::steady_clock;
  using detail::Matrix6d;
  using detail::Vector6d;
  const auto start = Clock::now();
  RegistrationResult result;
  result.pose = isFinite(guess) ? guess : Pose3::Identity();             // never a non-finite pose
  if (source.empty() || map.empty() || !isFinite(guess)) return result;  // InvalidInput
  if (!is_prepared_ || !(prepared_ == detail::MapFingerprint(map.points))) {
    throw Error("gicp: prepare(map) was not called for this map");
  }

  source_.clear();
  for (const Eigen::Vector3f& s : source) {
    if (s.allFinite()) source_.push_back(s);
  }
  if (source_.size() < config.min_correspondences || source_.empty()) {
    result.termination = Termination::TooFewCorrespondences;
    return result;
  }
  source_tree_.build(source_);
  detail::planeCovariances(source_, source_tree_, config, source_covariances_, source_normals_,
                           neighbours_);

  Pose3 T = orthonormalized(guess);
  const float max_d2 = config.max_correspondence_distance * config.max_correspondence_distance;
  double previous_error = -1.0;
  detail::PlaneInformation last_plane;

  for (int it = 0; it < config.max_iterations; ++it) {
    result.iterations = it + 1;
    const Eigen::Matrix3d Rd = T.linear();
    const Eigen::Matrix3f R = Rd.cast<float>();
    const Eigen::Vector3f t = T.translation().cast<float>();

    Matrix6d H = Matrix6d::Zero();
    Vector6d g = Vector6d::Zero();
    detail::PlaneInformation plane;
    double mahalanobis = 0.0, plane_sq = 0.0;
    std::uint32_t matched = 0;

    for (std::size_t i = 0; i < source_.size(); ++i) {
      if (!(source_normals_[i].squaredNorm() > 0.5f)) continue;  // no covariance
      const Eigen::Vector3f p = R * source_[i] + t;
      const Nearest nn = map.search.nearest(p);
      if (!nn.found() || nn.squared_distance > max_d2) continue;
      const auto j = static_cast<std::size_t>(nn.index);
      if (!(map_normals_[j].squaredNorm() > 0.5f)) continue;
      const Eigen::Vector3d pd = p.cast<double>();
      const Eigen::Vector3d e = pd - map.points[j].template cast<double>();
      const Eigen::Matrix3d C = map_covariances_[j].cast<double>() +
                                Rd * source_covariances_[i].cast<double>() * Rd.transpose();
      const Eigen::Matrix3d M = C.inverse();
      const double w = config.kernel.weight(std::sqrt(static_cast<double>(nn.squared_distance)));
      // e(delta) = e + dt - [p]x dtheta for the left perturbation: J = [I, -[p]x].
      Eigen::Matrix<double, 3, 6> J;
      J << Eigen::Matrix3d::Identity(), -detail::skew(pd);
      const Eigen::Matrix<double, 6, 3> JtM = J.transpose() * M;
      H.noalias() += w * JtM * J;
      g.noalias() += w * JtM * e;
      mahalanobis += e.dot(M * e);
      const Eigen::Vector3d n = map_normals_[j].cast<double>();
      const double r = n.dot(e);
      plane_sq += r * r;
      plane.add(pd, n, w);
      ++matched;
    }
    result.correspondences = matched;
    if (matched < config.min_correspondences || matched == 0) {
      result.termination = Termination::TooFewCorrespondences;
      result.pose = T;
      return result;
    }
    const double error = mahalanobis / matched;
    result.rmse = std::sqrt(plane_sq / matched);
    last_plane = plane;

    Matrix6d Hd = H;
    Hd.diagonal().array() += 1e-9 * (1.0 + H.trace());
    const Vector6d delta = -Hd.ldlt().solve(g);
    if (!delta.allFinite()) {
      result.termination = Termination::Degenerate;
      result.pose = T;
      return result;
    }
    T = detail::applyLeftIncrement(T, delta);

    if (delta.head<3>().norm() < config.translation_epsilon &&
        delta.tail<3>().norm() < config.rotation_epsilon) {
      result.termination = Termination::Converged;
      break;
    }
    if (previous_error >= 0.0 &&
        std::abs(previous_error - error) <= config.relative_error_epsilon * previous_error) {
      result.termination = Termination::ErrorPlateau;
      break;
    }
    previous_error = error;
    if (std::chrono::duration<double>(Clock::now() - start).count() > config.max_time) {
      result.termination = Termination::TimeLimit;
      break;
    }
    result.termination = Termination::MaxIterations;
  }

  if (result.usable() && last_plane.degenerate(config.min_information_ratio)) {
    result.termination = Termination::Degenerate;
  }
  result.pose = T;
  result.information = last_plane.information();
  if (!isFinite(result.pose)) {
    result.pose = guess;
    result.termination = Termination::InvalidInput;
  }
  return result;
}

}  // namespace drl
