#pragma once
// Global 3 DoF localization from a single scan: an exhaustive search over (x, y, yaw) that
// is exact on its lattice but prunes almost all of it by branch and bound.
//
//  - Score of a pose: mean over the scan points of a precomputed likelihood grid (a Gaussian
//    of the distance to the nearest map point), Olson 2009, "Real-time correlative scan
//    matching" (the correlative cost, rasterised once per map).
//  - Lattice: translations on the grid's cells (linear resolution r), rotations in steps
//    chosen so that the farthest scan point moves by at most one cell between two steps
//    (Olson 2009; Hess et al. 2016: acos(1 - r^2 / (2 d_max^2))).
//  - Bound: for each rotation, the translations are split into a quadtree whose nodes at
//    height h cover 2^h x 2^h lattice translations; the score of a node read from the level-h
//    max-pooled precomputation grid bounds every translation under it from above (Hess et al.
//    2016, "Real-Time Loop Closure in 2D LIDAR SLAM", Cartographer's
//    FastCorrelativeScanMatcher2D). Beyond Cartographer, whose roots are every rotation, a
//    node may also hold 2^g consecutive rotations (g <= h; rotation_group_levels at the
//    roots), bounded together by widening each point's window by the most that the group's
//    rotations move it (drl/global/scan_lattice.hpp); each step down halves the rotations
//    and quarters the translations. Roots are scored and visited best first and children
//    depth first, best first, so a good leaf comes early and raises the pruning threshold.
//
// Unlike Cartographer, which returns one best match, this keeps up to max_hypotheses leaves
// that are DISTINCT from each other (greedy non-maximum suppression: a leaf within
// nms_translation and nms_rotation of a better one is dropped), because the global stage must
// see the rivals of the best pose: in a long room the wrong poses that score well are slides
// along the long axis, and a symmetric room has several equally good poses. The pruning
// threshold is the largest of min_score, relative_score * best, and the worst kept score once
// max_hypotheses are held, so every distinct pose scoring at least relative_score * best (and
// min_score) is found, up to max_hypotheses.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

#include "drl/core/configured.hpp"
#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/pose_hypothesis.hpp"
#include "drl/global/branch_and_bound_config.hpp"
#include "drl/global/likelihood_grid.hpp"
#include "drl/global/precomputation_grids.hpp"
#include "drl/global/scan_lattice.hpp"
#include "drl/search/planar_map.hpp"

namespace drl {

struct BranchAndBoundResult {
  std::vector<PoseHypothesis> hypotheses;  // best first, mutually distinct, scores in [0, 1]
  bool ambiguous = false;                  // a distinct rival scores nearly as well as the best
  /// best / second-best score; +inf with fewer than two hypotheses (then every distinct
  /// pose the search skipped scored below relative_score * best: the ratio is at least
  /// 1 / relative_score).
  double best_over_second = std::numeric_limits<double>::infinity();
  // Search statistics.
  std::uint32_t points = 0;        // scan points used
  std::uint32_t angles = 0;        // rotations searched
  double angular_step = 0.0;       // rad
  std::uint64_t nodes_scored = 0;  // quadtree nodes (roots, inner, leaves) scored
  double time = 0.0;               // s
};

class BranchAndBound2D : public Configured<BranchAndBoundConfig> {
 public:
  using Configured::Configured;

  /// Builds the likelihood and precomputation grids once per map (the Localizer calls this
  /// when the map is set; search() calls it on first use). A new map, or a change of
  /// config.grid or config.levels, needs another prepare(). Jarvis (20.5 x 7.65 m): ~2 ms.
  template <class Search>
  void prepare(const PlanarMap<Search>& map) {
    prepare(map.points);
  }
  void prepare(const std::vector<Eigen::Vector2f>& map_points) {
    if (config.levels < 1 || config.levels > 16)
      throw Error("branch and bound: levels must be within [1, 16]");
    if (config.rotation_group_levels < 0 || config.rotation_group_levels > 16)
      throw Error("branch and bound: rotation_group_levels must be within [0, 16]");
    grid_ = LikelihoodGrid(config.grid);
    grid_.build(map_points);
    pyramid_ = PrecomputationGrids();
    if (!grid_.empty()) pyramid_.build(grid_, config.levels);
    // The default window: every robot position over the map points' bounding box.
    map_lo_ = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    map_hi_ = -map_lo_;
    for (const auto& p : map_points) {
      if (!p.allFinite()) continue;
      map_lo_ = map_lo_.cwiseMin(p.cast<double>());
      map_hi_ = map_hi_.cwiseMax(p.cast<double>());
    }
    prepared_ = true;
  }
  bool prepared() const { return prepared_; }
  const LikelihoodGrid& likelihoodGrid() const { return grid_; }
  const PrecomputationGrids& precomputationGrids() const { return pyramid_; }

  /// The Localizer's global-stage entry point: hypotheses best first (empty when none).
  template <class Search>
  std::vector<PoseHypothesis> estimate(const PlanarMap<Search>& map,
                                       const std::vector<Eigen::Vector2f>& source) {
    return search(map, source).hypotheses;
  }

  /// Full result: hypotheses, ambiguity and statistics. Prepares on first use.
  template <class Search>
  BranchAndBoundResult search(const PlanarMap<Search>& map,
                              const std::vector<Eigen::Vector2f>& source) {
    if (!prepared_) prepare(map);
    return search(source);
  }

  /// Search against the prepared map.
  BranchAndBoundResult search(const std::vector<Eigen::Vector2f>& source);

  /// Mean likelihood of the scan at a pose, in [0, 1] (the search's objective, for tests and
  /// diagnostics; uses the level-0 grid without lattice rounding of the pose).
  double scoreAt(const std::vector<Eigen::Vector2f>& source, const Pose2& pose) const {
    if (grid_.empty()) return 0.0;
    double s = 0.0;
    std::size_t n = 0;
    for (const auto& p : source) {
      if (!p.allFinite()) continue;
      s += grid_.score((pose * p.cast<double>()).cast<float>());
      ++n;
    }
    return n ? s / static_cast<double>(n) : 0.0;
  }

 private:
  struct Candidate {
    std::int32_t tx = 0, ty = 0;  // lattice translation (cells)
    std::uint32_t angle = 0;      // index into angles_
    std::uint32_t score = 0;      // sum of grid values (bound for inner nodes)
  };

  std::size_t maxHypotheses() const { return std::max<std::uint32_t>(config.max_hypotheses, 1); }
  /// relative_score * best as a score sum.
  std::uint32_t relativeSum() const {
    if (kept_.empty()) return 0;
    return static_cast<std::uint32_t>(
        std::ceil(std::clamp(config.relative_score, 0.0, 1.0) * kept_.front().score));
  }
  std::uint32_t threshold() const {
    std::uint32_t t = std::max(min_sum_, relativeSum());
    if (kept_.size() >= maxHypotheses()) t = std::max(t, kept_.back().score);
    return t;
  }

  bool near(const Candidate& a, const Candidate& b) const {
    const double r = grid_.resolution();
    const double dt =
        r * std::hypot(static_cast<double>(a.tx - b.tx), static_cast<double>(a.ty - b.ty));
    const double da = std::abs(normalizeAngle(angles_[a.angle] - angles_[b.angle]));
    return dt <= config.nms_translation && da <= config.nms_rotation;
  }

  /// Greedy non-maximum suppression on insertion; kept_ stays sorted best first.
  void offer(const Candidate& c) {
    for (const Candidate& k : kept_) {
      if (k.score >= c.score && near(k, c)) return;  // a better pose already stands for it
    }
    std::erase_if(kept_, [&](const Candidate& k) { return near(k, c); });
    const auto pos =
        std::upper_bound(kept_.begin(), kept_.end(), c,
                         [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
    kept_.insert(pos, c);
    // The relative threshold may have risen: drop what no longer qualifies.
    const std::uint32_t floor = std::max(relativeSum(), min_sum_);
    while (!kept_.empty() && kept_.back().score < floor) kept_.pop_back();
    if (kept_.size() > maxHypotheses()) kept_.resize(maxHypotheses());
  }

  /// Visits the children of `node` (rotations [node.angle, + 2^g), translations 2^h cells per
  /// axis): each halves the rotations (g > 0) and quarters the translations (h > 0).
  void descend(const Candidate& node, int g, int h) {
    if (g == 0 && h == 0) {
      offer(node);
      return;
    }
    const int cg = std::max(g - 1, 0), ch = h - 1;  // g <= h: h > 0 here
    const std::int32_t s = 1 << ch;
    std::array<Candidate, 8> children;
    int n = 0;
    for (int half = 0; half < (g > 0 ? 2 : 1); ++half) {
      const std::uint32_t lo = node.angle + (half ? 1u << (g - 1) : 0u);
      if (lo >= lattice_.angles()) continue;
      for (int c = 0; c < 4; ++c) {
        const std::int32_t tx = node.tx + ((c & 1) ? s : 0), ty = node.ty + ((c & 2) ? s : 0);
        if (tx > tx_max_ || ty > ty_max_) continue;
        Candidate child{tx, ty, lo, lattice_.bound(lo, cg, tx, ty, ch)};
        ++nodes_;
        if (child.score < threshold()) continue;
        children[static_cast<std::size_t>(n++)] = child;
      }
    }
    // Insertion sort, best first (at most eight; std::sort trips GCC's -Warray-bounds here).
    for (int c = 1; c < n; ++c) {
      for (int d = c; d > 0 && children[static_cast<std::size_t>(d)].score >
                                   children[static_cast<std::size_t>(d - 1)].score;
           --d) {
        std::swap(children[static_cast<std::size_t>(d)], children[static_cast<std::size_t>(d - 1)]);
      }
    }
    for (int c = 0; c < n; ++c) {
      // The threshold rises as leaves are found: re-check before descending.
      if (children[static_cast<std::size_t>(c)].score < threshold()) break;
      descend(children[static_cast<std::size_t>(c)], cg, ch);
    }
  }

  LikelihoodGrid grid_;
  PrecomputationGrids pyramid_;
  Eigen::Vector2d map_lo_ = Eigen::Vector2d::Zero(), map_hi_ = Eigen::Vector2d::Zero();
  bool prepared_ = false;

  // Per-search state, kept to reuse the buffers.
  std::vector<Eigen::Vector2f> points_;
  std::vector<double> angles_;
  ScanLattice lattice_;
  std::vector<Candidate> roots_, kept_;
  std::size_t points_used_ = 0;
  std::int32_t tx_max_ = 0, ty_max_ = 0;
  std::uint32_t min_sum_ = 0;
  std::uint64_t nodes_ = 0;
};

// ---------------------------------------------------------------------------------------------

inline BranchAndBoundResult BranchAndBound2D::search(const std::vector<Eigen::Vector2f>& source) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  BranchAndBoundResult result;
  kept_.clear();
  nodes_ = 0;
  if (!prepared_ || grid_.empty()) return result;

  // Translation window on the lattice t = r * (tx, ty): the region, clipped to the map
  // points' bounding box (a robot outside it sees no wall from inside; the clip also keeps
  // huge regions from overflowing the lattice indices).
  const double r = grid_.resolution();
  Eigen::Vector2d lo = map_lo_, hi = map_hi_;
  if (config.region) {
    const SearchRegion& g = *config.region;
    // An infinite half extent means "no limit"; anything NaN or a non-finite centre is
    // nothing to search.
    if (!g.center.allFinite() || g.half_extent.hasNaN() || !std::isfinite(g.yaw_center) ||
        std::isnan(g.yaw_half_range)) {
      return result;
    }
    lo = lo.cwiseMax(g.center - g.half_extent.cwiseAbs());
    hi = hi.cwiseMin(g.center + g.half_extent.cwiseAbs());
  }
  if (!lo.allFinite() || !hi.allFinite()) return result;
  const auto tx_min = static_cast<std::int32_t>(std::ceil(lo.x() / r - 1e-9));
  const auto ty_min = static_cast<std::int32_t>(std::ceil(lo.y() / r - 1e-9));
  tx_max_ = static_cast<std::int32_t>(std::floor(hi.x() / r + 1e-9));
  ty_max_ = static_cast<std::int32_t>(std::floor(hi.y() / r + 1e-9));
  if (tx_min > tx_max_ || ty_min > ty_max_) return result;

  // Search points: finite, within range, evenly strided down to max_points. Points farther
  // than the grid's diagonal never land on the map from inside it: dropping them also bounds
  // the farthest point, hence the number of rotations.
  points_.clear();
  float d_max = 0.0f;
  const auto diagonal = static_cast<float>(r * std::hypot(grid_.width(), grid_.height()));
  const float max_range = std::min(config.max_range, diagonal);
  const float max_range2 = max_range * max_range;
  std::size_t usable = 0;
  for (const auto& p : source) usable += p.allFinite() && p.squaredNorm() <= max_range2;
  const std::size_t want =
      std::min<std::size_t>(usable, std::max<std::uint32_t>(config.max_points, 1));
  if (usable < std::max<std::uint32_t>(config.min_points, 1)) return result;
  {
    std::size_t k = 0;
    for (const auto& p : source) {
      if (!(p.allFinite() && p.squaredNorm() <= max_range2)) continue;
      // Bresenham-like even pick of `want` out of `usable`.
      if ((k * want) / usable != ((k + 1) * want) / usable) {
        points_.push_back(p);
        d_max = std::max(d_max, p.norm());
      }
      ++k;
    }
  }
  points_used_ = points_.size();
  result.points = static_cast<std::uint32_t>(points_used_);

  // Rotation lattice (Olson 2009: the farthest point moves at most one cell per step).
  double step = config.angular_step;
  if (!(step > 0.0)) {
    const double d = std::max<double>(d_max, r);
    step = std::acos(std::clamp(1.0 - r * r / (2.0 * d * d), -1.0, 1.0));
    step = std::clamp(step, config.min_angular_step, config.max_angular_step);
  }
  angles_.clear();
  double yaw_c = 0.0, yaw_half = std::numbers::pi;
  if (config.region) {
    yaw_c = config.region->yaw_center;
    yaw_half = std::max(0.0, config.region->yaw_half_range);
  }
  if (yaw_half >= std::numbers::pi) {
    const auto n = static_cast<std::uint32_t>(std::ceil(2.0 * std::numbers::pi / step - 1e-9));
    step = 2.0 * std::numbers::pi / n;
    for (std::uint32_t k = 0; k < n; ++k) angles_.push_back(normalizeAngle(yaw_c + k * step));
  } else {
    const auto n = static_cast<std::int32_t>(std::floor(yaw_half / step + 1e-9));
    for (std::int32_t k = -n; k <= n; ++k) angles_.push_back(normalizeAngle(yaw_c + k * step));
  }
  result.angles = static_cast<std::uint32_t>(angles_.size());
  result.angular_step = step;

  lattice_.build(points_, angles_, step, grid_, pyramid_, config.rotation_group_levels);
  const std::size_t n = points_used_;

  min_sum_ = static_cast<std::uint32_t>(std::ceil(
      std::clamp(config.min_score, 0.0, 1.0) * LikelihoodGrid::kMaxValue * static_cast<double>(n)));
  min_sum_ = std::max<std::uint32_t>(min_sum_, 1);  // a pose matching nothing is no hypothesis

  // Roots at the top level of every rotation group, visited best first.
  const int top = pyramid_.levels() - 1, groups = lattice_.groupLevels();
  const std::int32_t span = 1 << top;
  roots_.clear();
  for (std::uint32_t a = 0; a < lattice_.angles(); a += 1u << groups) {
    for (std::int32_t ty = ty_min; ty <= ty_max_; ty += span) {
      for (std::int32_t tx = tx_min; tx <= tx_max_; tx += span) {
        const std::uint32_t s = lattice_.bound(a, groups, tx, ty, top);
        ++nodes_;
        if (s >= min_sum_) roots_.push_back({tx, ty, a, s});
      }
    }
  }
  std::sort(roots_.begin(), roots_.end(),
            [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  for (const Candidate& root : roots_) {
    if (root.score < threshold()) break;
    descend(root, groups, top);
  }

  const double norm = 1.0 / (LikelihoodGrid::kMaxValue * static_cast<double>(n));
  for (const Candidate& c : kept_) {
    PoseHypothesis h;
    h.pose = toPose3(makePose2(r * c.tx, r * c.ty, angles_[c.angle]));
    h.score = c.score * norm;
    result.hypotheses.push_back(h);
  }
  if (result.hypotheses.size() >= 2 && result.hypotheses[1].score > 0.0) {
    result.best_over_second = result.hypotheses[0].score / result.hypotheses[1].score;
    result.ambiguous = result.best_over_second < config.ambiguity_ratio;
  }
  result.nodes_scored = nodes_;
  result.time = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace drl
