#pragma once
// A global-stage hypothesis: a pose of the robot base in the map with the estimator's score,
// before refinement and validation.

#include "drl/core/pose.hpp"

namespace drl {

struct PoseHypothesis {
  Pose3 pose = Pose3::Identity();
  double score = 0.0;  // estimator-specific, higher is better
};

}  // namespace drl
