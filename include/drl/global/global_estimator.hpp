#pragma once
// The GlobalEstimator policy (paper section 2.3): pose hypotheses of the robot in the map
// with scores, best first, from the preprocessed source alone (no prior), e.g. branch and
// bound over grids (drl/global/branch_and_bound_2d.hpp) or features + RANSAC
// (drl/adapters/pcl_feature_global.hpp). An estimator that searches around the last accepted
// pose (re-acquisition after a loss, drl/global/orientation_search.hpp) takes it as a third
// argument and is given std::nullopt when there is none:
//   std::vector<PoseHypothesis> estimate(const Map&, const std::vector<Map::Vec>& source);
//   std::vector<PoseHypothesis> estimate(const Map&, const std::vector<Map::Vec>& source,
//                                        const std::optional<Pose3>& last_accepted);
// The Localizer refines, validates and ranks the hypotheses (drl/global/hypothesis_ranking.hpp).
//
//   struct StartAtOrigin {
//     template <class Map>
//     std::vector<PoseHypothesis> estimate(const Map&, const std::vector<typename Map::Vec>&) {
//       return {PoseHypothesis{Pose3::Identity(), 1.0}};
//     }
//   };

#include <concepts>
#include <optional>
#include <vector>

#include "drl/core/pose.hpp"
#include "drl/core/pose_hypothesis.hpp"

namespace drl {

template <class G, class Map>
concept GlobalEstimatorWithPrior = requires(G& g, const Map& map,
                                            const std::vector<typename Map::Vec>& source,
                                            const std::optional<Pose3>& last) {
  { g.estimate(map, source, last) } -> std::convertible_to<std::vector<PoseHypothesis>>;
};

template <class G, class Map>
concept GlobalEstimator = GlobalEstimatorWithPrior<G, Map> ||
    requires(G& g, const Map& map, const std::vector<typename Map::Vec>& source) {
  { g.estimate(map, source) } -> std::convertible_to<std::vector<PoseHypothesis>>;
};

/// Runs the estimator, giving it the last accepted pose when it takes one.
template <class G, class Map>
requires GlobalEstimator<G, Map> std::vector<PoseHypothesis> estimateHypotheses(
    G& estimator, const Map& map, const std::vector<typename Map::Vec>& source,
    const std::optional<Pose3>& last) {
  if constexpr (GlobalEstimatorWithPrior<G, Map>) {
    return estimator.estimate(map, source, last);
  } else {
    (void)last;
    return estimator.estimate(map, source);
  }
}

}  // namespace drl
