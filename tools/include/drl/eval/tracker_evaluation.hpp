#pragma once
// Scoring a 6 DoF estimate against an external tracker's trajectory (drl/replay/
// tracker_trajectory.hpp): the tracker's clock origin is unknown and it follows a marker, not
// the robot base, so the trajectory is started at a known stamp, the time offset is searched
// around it and, besides the rigid alignment of the frames, the marker-to-base offset is fitted
// (drl/eval/hand_eye_alignment.hpp).

#include <vector>

#include "drl/core/pose.hpp"
#include "drl/eval/hand_eye_alignment.hpp"
#include "drl/eval/trajectory_evaluation.hpp"
#include "drl/replay/tum_trajectory.hpp"

namespace drl::eval {

struct TrackerEvaluation {
  EvaluationOptions options;
  EvaluationResult rigid;  ///< frames aligned rigidly, time offset searched
  /// The estimate's poses and the tracker's, paired at the found time offset.
  std::vector<Pose3> estimate, tracker;
};

/// Shifts `tracker` to start at `start_stamp` (the first scan's), then evaluates `estimate`
/// against it in 6 DoF with the frames aligned and the time offset searched within
/// +-search_time_offset seconds; the pairs it found are kept for alignHandEye.
inline TrackerEvaluation evaluateAgainstTracker(const Trajectory& estimate, Trajectory tracker,
                                                double start_stamp, double search_time_offset) {
  const double shift = start_stamp - tracker.front().stamp;
  for (auto& p : tracker) p.stamp += shift;
  TrackerEvaluation out;
  out.options.mode = ErrorMode::Full6Dof;
  out.options.align = true;
  out.options.search_time_offset = search_time_offset;
  out.rigid = evaluate(estimate, tracker, out.options);
  const auto assoc = detail::associate(estimate, sortedByStamp(tracker), out.rigid.time_offset,
                                       out.options.max_gt_gap);
  for (std::size_t k = 0; k < assoc.estimate_index.size(); ++k) {
    out.estimate.push_back(estimate[assoc.estimate_index[k]].pose);
    out.tracker.push_back(assoc.ground_truth[k]);
  }
  return out;
}

}  // namespace drl::eval
