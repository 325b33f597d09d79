#pragma once
// Re-acquisition after a tracking loss for a hand-held / flying depth camera: a "global" stage
// (the Localizer's stage 3, paper section 2.3) that searches orientations around the last
// accepted pose instead of the whole map. A camera that turned away from the mapped area and
// back has barely moved but may face 30 - 60 deg away from where it was last tracked, far
// outside ICP's basin of convergence; its position, though, is still close (ICP's reach covers
// it). So: a grid of yaw x pitch offsets in the camera body frame (about its up and its left
// axes), each scored by the fraction of a fixed subsample of the cloud that lands within
// score_distance of the map (one O(1) voxel-hash probe per point), the best few distinct ones
// returned for the Localizer to refine (recovery ICP) and validate (global_validation). Without a
// last pose there is nothing to search around and it returns nothing.
//
// Cost: yaw_steps x pitch_steps x sample_points probes (default 17 x 9 x 200 = 30 600, ~1 ms),
// plus the refinement of at most max_hypotheses candidates. It runs only while lost.
// Nothing allocates once warm except the returned vector (while lost only).

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/pose_hypothesis.hpp"
#include "drl/global/orientation_search_config.hpp"

namespace drl {

class OrientationSearch {
 public:
  OrientationSearchConfig config;

  OrientationSearch() = default;
  explicit OrientationSearch(const OrientationSearchConfig& c) : config(c) { c.validate(); }

  template <class Map>
  std::vector<PoseHypothesis> estimate(const Map& map, const std::vector<Eigen::Vector3f>& source,
                                       const std::optional<Pose3>& last) {
    std::vector<PoseHypothesis> out;
    if (!last || source.empty() || map.empty()) return out;
    const std::size_t stride = std::max<std::size_t>(1, source.size() / config.sample_points);
    scored_.clear();
    const float d2 = config.score_distance * config.score_distance;
    for (int i = 0; i < config.yaw_steps; ++i) {
      const double yaw = offset(i, config.yaw_steps, config.max_yaw);
      for (int j = 0; j < config.pitch_steps; ++j) {
        const double pitch = offset(j, config.pitch_steps, config.max_pitch);
        const Pose3 h = *last * makePose3(0, 0, 0, 0, pitch, yaw);
        const Eigen::Matrix3f R = h.linear().cast<float>();
        const Eigen::Vector3f t = h.translation().cast<float>();
        std::uint32_t near = 0, used = 0;
        for (std::size_t k = 0; k < source.size(); k += stride, ++used) {
          const auto nn = map.search.nearest(R * source[k] + t);
          near += nn.found() && nn.squared_distance <= d2;
        }
        const double score = used ? static_cast<double>(near) / used : 0.0;
        if (score >= config.min_score) scored_.push_back({h, score});
      }
    }
    std::sort(scored_.begin(), scored_.end(),
              [](const PoseHypothesis& a, const PoseHypothesis& b) { return a.score > b.score; });
    for (const PoseHypothesis& h : scored_) {
      if (out.size() >= config.max_hypotheses) break;
      const bool distinct = std::none_of(out.begin(), out.end(), [&](const PoseHypothesis& o) {
        return rotationAngle(o.pose.linear().transpose() * h.pose.linear()) < config.min_separation;
      });
      if (distinct) out.push_back(h);
    }
    return out;
  }

 private:
  static double offset(int i, int steps, double max) {
    return steps == 1 ? 0.0 : -max + 2.0 * max * i / (steps - 1);
  }
  std::vector<PoseHypothesis> scored_;
};

}  // namespace drl
