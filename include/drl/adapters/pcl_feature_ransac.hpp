#pragma once
// RANSAC with pre-rejection over descriptor correspondences (Buch, Kraft, Kamarainen, Petersen
// and Krueger, "Pose estimation using local structure-specific shape and appearance context",
// ICRA 2013 - PCL's SampleConsensusPrerejective), returning several distinct pose hypotheses
// with scores, for the feature-based global estimator (drl/adapters/pcl_feature_global.hpp,
// which says why it is not PCL's). Seeded and reproducible; minimal samples of two
// correspondences in SE(2), three in SE(3), fitted by the one rigid fit
// (drl/registration/rigid_fit.hpp). A sample is discarded before any scoring when the edge
// lengths of the source and map polygons differ by more than the similarity threshold, and (an
// addition, cheap with oriented normals) when a sampled normal does not map onto its
// correspondence's normal.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "drl/adapters/pcl_feature_global_config.hpp"
#include "drl/adapters/pcl_feature_types.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/pose_hypothesis.hpp"
#include "drl/registration/rigid_fit.hpp"

namespace drl {

namespace feature_detail {

/// Rigid transform (dst = T * src) from a minimal sample; false when degenerate.
inline bool fitPlanar(const Eigen::Vector3f* src, const Eigen::Vector3f* dst, Pose3& out) {
  const Eigen::Vector2d a = (src[1] - src[0]).head<2>().cast<double>();
  const Eigen::Vector2d b = (dst[1] - dst[0]).head<2>().cast<double>();
  if (a.squaredNorm() < 1e-12 || b.squaredNorm() < 1e-12) return false;
  const double yaw = std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x());
  const Eigen::Rotation2Dd R(yaw);
  const Eigen::Vector2d cs = 0.5 * (src[0] + src[1]).head<2>().cast<double>();
  const Eigen::Vector2d cd = 0.5 * (dst[0] + dst[1]).head<2>().cast<double>();
  const Eigen::Vector2d t = cd - R * cs;
  out = toPose3(makePose2(t.x(), t.y(), yaw));
  return true;
}

inline bool fitSpatial(const Eigen::Vector3f* src, const Eigen::Vector3f* dst, Pose3& out) {
  // Collinear samples leave the rotation about their line free.
  const Eigen::Vector3d s0 = src[0].cast<double>();
  const double area = (src[1].cast<double>() - s0).cross(src[2].cast<double>() - s0).norm();
  if (area < 1e-6) return false;
  const Pose3 T = rigidFit(src, dst, 3);
  if (!T.matrix().allFinite()) return false;
  out = T;
  return true;
}

/// Descriptor correspondences: source keypoint i has count[i] candidate map keypoints
/// candidates[i * k + j]; usable lists the source keypoints with at least one.
struct FeatureMatches {
  int k = 1;
  std::vector<int> candidates;
  std::vector<int> count;
  std::vector<int> usable;
};

/// The RANSAC loop: up to rc.max_hypotheses distinct hypotheses, best first. `score(pose,
/// needed)` returns the inlier fraction of the scoring points at `pose`, or < 0 once `needed`
/// inliers cannot be reached; `scoring_points` of them, `min_inliers` needed for any
/// hypothesis. `start` is when the time limit started. Fills the RANSAC fields of `stats`.
template <bool kPlanar, class Score>
std::vector<PoseHypothesis> ransacHypotheses(const FeatureRansacConfig& rc, const FeatureSet& src,
                                             const FeatureSet& map, const FeatureMatches& m,
                                             std::size_t scoring_points, std::size_t min_inliers,
                                             Score&& score, FeatureGlobalStats& stats,
                                             std::chrono::steady_clock::time_point start) {
  constexpr int kSample = kPlanar ? 2 : 3;
  const int k = m.k;
  const std::vector<int>& candidates = m.candidates;
  const std::vector<int>& candidate_count = m.count;
  const std::vector<int>& usable = m.usable;
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  auto distinct = [&](const Pose3& a, const Pose3& b) {
    const Pose3 d = a.inverse(Eigen::Isometry) * b;
    return d.translation().norm() > rc.hypothesis_min_translation ||
           rotationAngle(d.linear()) > rc.hypothesis_min_rotation;
  };
  const std::size_t max_h = static_cast<std::size_t>(std::max(1, rc.max_hypotheses));
  // Confidence bound: the probability that one drawn pair (source keypoint, candidate) is
  // consistent with the best pose, averaged over the draws; a minimal sample is all-correct
  // with q^n. Needs ceil(log(1 - confidence) / log(1 - q^n)) samples.
  int required = 0;
  const float consistent_d2 = rc.inlier_distance * rc.inlier_distance;
  auto updateRequired = [&](const Pose3& pose) {
    if (!(rc.confidence > 0.0 && rc.confidence < 1.0)) return;
    const Eigen::Matrix3f R = pose.linear().cast<float>();
    const Eigen::Vector3f t = pose.translation().cast<float>();
    double q = 0.0;
    for (const int i : usable) {
      const Eigen::Vector3f p = R * src.points[static_cast<std::size_t>(i)] + t;
      const int n = candidate_count[static_cast<std::size_t>(i)];
      int consistent = 0;
      for (int j = 0; j < n; ++j) {
        const int c = candidates[static_cast<std::size_t>(i) * static_cast<std::size_t>(k) +
                                 static_cast<std::size_t>(j)];
        consistent += (map.points[static_cast<std::size_t>(c)] - p).squaredNorm() <= consistent_d2;
      }
      q += static_cast<double>(consistent) / n;
    }
    q /= static_cast<double>(usable.size());
    const double p_sample = std::pow(q, kSample);
    if (p_sample <= 0.0) return;
    const double need =
        p_sample >= 1.0 ? 1.0 : std::ceil(std::log(1.0 - rc.confidence) / std::log(1.0 - p_sample));
    required = static_cast<int>(std::min<double>(need, std::numeric_limits<int>::max()));
    stats.required_iterations = required;
  };
  std::vector<PoseHypothesis> best;  // sorted by score, descending, pairwise distinct

  std::mt19937_64 rng(rc.seed);
  std::uniform_int_distribution<std::size_t> pick_source(0, usable.size() - 1);
  const float min_d2 = rc.min_sample_distance * rc.min_sample_distance;
  const float sim = std::clamp(rc.similarity_threshold, 0.0f, 1.0f);
  const bool check_normals = rc.max_normal_angle < static_cast<float>(std::numbers::pi);
  const float cos_normal = std::cos(rc.max_normal_angle);
  Eigen::Vector3f sp[3], mp[3];
  int si[3], mi[3];
  for (int it = 0; it < rc.max_iterations; ++it) {
    if (rc.max_time > 0.0 && (it & 255) == 0 && elapsed() > rc.max_time) break;
    if (required > 0 && it >= std::max(required, rc.min_iterations)) break;
    ++stats.iterations;
    // Sample distinct, well-separated source keypoints, then one candidate each.
    bool ok = true;
    for (int s = 0; s < kSample && ok; ++s) {
      si[s] = usable[pick_source(rng)];
      sp[s] = src.points[static_cast<std::size_t>(si[s])];
      for (int r = 0; r < s && ok; ++r)
        ok = si[r] != si[s] && (sp[r] - sp[s]).squaredNorm() >= min_d2;
      std::uniform_int_distribution<int> pick_candidate(
          0, candidate_count[static_cast<std::size_t>(si[s])] - 1);
      mi[s] = candidates[static_cast<std::size_t>(si[s]) * static_cast<std::size_t>(k) +
                         static_cast<std::size_t>(pick_candidate(rng))];
      mp[s] = map.points[static_cast<std::size_t>(mi[s])];
    }
    // Pre-rejection (Buch et al. 2013): polygon edge lengths must agree.
    for (int a = 0; a < kSample && ok; ++a) {
      for (int b = a + 1; b < kSample && ok; ++b) {
        const float ls = (sp[a] - sp[b]).norm(), lm = (mp[a] - mp[b]).norm();
        ok = std::min(ls, lm) >= sim * std::max(ls, lm);
      }
    }
    Pose3 pose = Pose3::Identity();
    if (ok) ok = kPlanar ? fitPlanar(sp, mp, pose) : fitSpatial(sp, mp, pose);
    if (ok && check_normals) {
      const Eigen::Matrix3f R = pose.linear().cast<float>();
      for (int s = 0; s < kSample && ok; ++s) {
        ok = (R * src.normals[static_cast<std::size_t>(si[s])])
                 .dot(map.normals[static_cast<std::size_t>(mi[s])]) >= cos_normal;
      }
    }
    if (!ok) {
      ++stats.prerejected;
      continue;
    }
    // Only a hypothesis that can enter the list is worth scoring to the end.
    std::size_t needed = min_inliers;
    if (best.size() == max_h) {
      // Strictly more inliers than the worst kept (rounded: score is inliers / points).
      const auto worst = static_cast<std::size_t>(
          std::llround(best.back().score * static_cast<double>(scoring_points)));
      needed = std::max(needed, worst + 1);
    }
    ++stats.scored;
    const double sc = score(pose, needed);
    if (sc < 0.0 || sc * static_cast<double>(scoring_points) < static_cast<double>(needed) - 0.5)
      continue;
    // Keep the list distinct: a better hypothesis replaces the ones it is close to.
    bool dominated = false;
    for (const auto& h : best) {
      if (!distinct(h.pose, pose) && h.score >= sc) {
        dominated = true;
        break;
      }
    }
    if (dominated) continue;
    std::erase_if(best, [&](const PoseHypothesis& h) { return !distinct(h.pose, pose); });
    const auto at = std::find_if(best.begin(), best.end(),
                                 [&](const PoseHypothesis& h) { return h.score < sc; });
    const bool new_best = at == best.begin();
    best.insert(at, PoseHypothesis{pose, sc});
    if (new_best) updateRequired(pose);
    if (best.size() > max_h) best.pop_back();
  }
  return best;
}

}  // namespace feature_detail

}  // namespace drl
