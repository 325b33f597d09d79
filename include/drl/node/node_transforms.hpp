#pragma once
// The transform side of a localization node (drl/node/planar_node_core.hpp,
// spatial_node_core.hpp): /tf and /tf_static samples in a bounded TransformBuffer, the rules
// for which edges the node takes, when a waiting input is given up on, and an initial pose
// carried along the odometry from its stamp (AMCL's behaviour).

#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include "drl/core/pose.hpp"
#include "drl/core/transform_buffer.hpp"
#include "drl/node/node_config.hpp"
#include "drl/node/node_update.hpp"

namespace drl {

class NodeTransforms {
 public:
  explicit NodeTransforms(const NodeConfig& config) : config_(config) {}

  /// One transform of /tf (or /tf_static with `is_static`). Returns false when it was ignored
  /// (an edge into the map frame) or refused (non-finite, a loop), counted either way.
  bool add(const std::string& parent, const std::string& child, double stamp,
           const Pose3& parent_from_child, bool is_static, NodeCounters& counters) {
    // Compared as views without a leading '/': no copy per message.
    const std::string_view p = withoutSlash(parent), c = withoutSlash(child);
    // Edges into the map frame (another localizer's, or a recording's) and the node's own
    // map -> odom would re-parent the tree it publishes into; the pipeline needs neither.
    if (c == config_.global_frame_id ||
        (p == config_.global_frame_id && c == config_.odom_frame_id)) {
      ++counters.transforms_ignored;
      counters.last_problem =
          "ignored transform " + std::string(p) + " -> " + std::string(c) + " (the map frame's)";
      return false;
    }
    try {
      if (is_static) {
        buffer_.setStatic(parent, child, parent_from_child);
      } else {
        if (std::isfinite(stamp) && stamp < newest_ - config_.max_time_backwards) {
          ++counters.clock_resets;
          counters.last_problem = "the clock jumped back from " + std::to_string(newest_) +
                                  " s to " + std::to_string(stamp) +
                                  " s: the transforms and queued inputs of the old time are "
                                  "dropped (a bag played again? a simulator reset?)";
          buffer_.forgetDynamic();
          newest_ = -INFINITY;
          reset_stamp_ = stamp;
        }
        buffer_.add(parent, child, stamp, parent_from_child);
        if (!(stamp <= newest_)) newest_ = stamp;
      }
      return true;
    } catch (const TransformError& e) {
      ++counters.transforms_invalid;
      counters.last_problem = e.what();
      return false;
    }
  }

  const TransformBuffer& buffer() const { return buffer_; }

  /// After a clock reset, once: the inputs stamped after this are of the old timeline, and the
  /// core drops them from its queue.
  std::optional<double> takeClockReset() {
    if (!reset_stamp_) return std::nullopt;
    const double old_after = *reset_stamp_ + config_.max_time_backwards;
    reset_stamp_.reset();
    return old_after;
  }

  /// The base in the odometry frame at `stamp` (throws TransformError when not covered).
  Pose3 odometry(double stamp) const {
    return buffer_.lookup(config_.odom_frame_id, config_.base_frame_id, stamp);
  }

  /// True when an input whose transforms end at `end_time` and are not covered yet never will
  /// be: the newest transform is already NodeConfig::max_transform_wait past it.
  bool gaveUpOn(double end_time) const { return newest_ - end_time > config_.max_transform_wait; }

  /// Forgets samples older than NodeConfig::transform_history before the newest (bounded
  /// memory in a long-running node).
  void forgetOld() {
    if (std::isfinite(newest_)) buffer_.forgetBefore(newest_ - config_.transform_history);
  }

  /// `pose` (the base in the map at `pose_stamp`) moved along the odometry to the time of
  /// `odometry_now`; as given when `pose_stamp` is NaN or the transforms do not reach it.
  Pose3 carryAlongOdometry(const Pose3& pose, double pose_stamp, const Pose3& odometry_now) const {
    if (!std::isfinite(pose_stamp)) return pose;
    try {
      return pose * odometry(pose_stamp).inverse(Eigen::Isometry) * odometry_now;
    } catch (const TransformError&) {
      return pose;  // the transforms do not reach back (or forward) to its stamp
    }
  }

 private:
  static std::string_view withoutSlash(const std::string& frame) {
    std::string_view v = frame;
    if (!v.empty() && v.front() == '/') v.remove_prefix(1);
    return v;
  }

  NodeConfig config_;
  TransformBuffer buffer_;
  double newest_ = -INFINITY;
  std::optional<double> reset_stamp_;
};

}  // namespace drl
