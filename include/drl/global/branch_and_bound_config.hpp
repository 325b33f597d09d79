#pragma once
// Parameters of the 2D branch-and-bound search (drl/global/branch_and_bound_2d.hpp) and its
// search region.

#include <Eigen/Core>
#include <cstdint>
#include <numbers>
#include <optional>

#include "drl/core/pose.hpp"
#include "drl/global/likelihood_grid_config.hpp"

namespace drl {

/// A search region: robot positions in center +- half_extent (map frame, m) and headings in
/// yaw_center +- yaw_half_range (rad; >= pi means every heading).
struct SearchRegion {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d half_extent = Eigen::Vector2d::Constant(1.0);
  double yaw_center = 0.0;
  double yaw_half_range = std::numbers::pi;
};

struct BranchAndBoundConfig {
  /// Score grid: cell size = linear resolution of the search lattice, Gaussian sigma.
  LikelihoodGridConfig grid{.resolution = 0.05f, .sigma = 0.0f, .truncation_sigmas = 3.0f};
  /// Precomputation levels; the roots cover 2^(levels-1) cells per axis.
  int levels = 7;
  /// Rotation step (rad); 0 derives it from the scan's farthest point (Olson 2009), clamped to
  /// [min_angular_step, max_angular_step].
  double angular_step = 0.0;
  double min_angular_step = radians(0.05);
  double max_angular_step = radians(5.0);
  /// Rotation groups: a root holds up to 2^rotation_group_levels consecutive rotations (at
  /// most 2^(levels-1)), bounded together (drl/global/scan_lattice.hpp); 0 = every rotation
  /// is a root of its own (Hess et al. 2016). The best pose is the same, the work is not: on a
  /// 50 m synthetic warehouse 5 scored the fewest nodes in the least time of 3, 4, 5 and 6;
  /// bench_warehouse's BM_Warehouse_Search and bench_global pair it with 0 (1.2-1.6x faster).
  int rotation_group_levels = 5;
  /// Where to search; nullopt = every position over the map's bounding box, every heading.
  std::optional<SearchRegion> region;
  /// Scan points used by the search (evenly strided subsample of the finite points); the
  /// score's resolution is 1 / max_points, the cost is linear in it. The search only has to
  /// put the truth among the hypotheses (refinement and validation use the whole scan): on
  /// Jarvis 100, 150 and 200 points gave the same results, 100 in half the time of 200.
  std::uint32_t max_points = 100;
  /// Points farther than this from the robot are not used (m).
  float max_range = 1e9f;
  /// Fewer usable points than this: no hypothesis (a pose from a handful of points is noise).
  std::uint32_t min_points = 10;
  /// Hypotheses must score at least min_score and relative_score * best, in [0, 1]. The
  /// lower relative_score, the more rivals are reported but the less is pruned (on Jarvis 0.5
  /// costs 3x the time of 0.75). 0.75 keeps every rival that could come within
  /// HypothesisRankingConfig::min_ratio_over_rival (1.2) of the best after refinement.
  double min_score = 0.3;
  double relative_score = 0.75;
  std::uint32_t max_hypotheses = 8;
  /// Non-maximum suppression: two poses closer than both are the same hypothesis.
  double nms_translation = 0.5;  // m
  double nms_rotation = radians(10.0);
  /// The result is ambiguous when best / second-best distinct score is below this.
  double ambiguity_ratio = 1.05;
};

}  // namespace drl
