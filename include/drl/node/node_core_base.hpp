#pragma once
// What the 3 DoF and 6 DoF node cores (drl/node/planar_node_core.hpp, spatial_node_core.hpp)
// share around their input queues: the transforms (NodeTransforms), the initial pose waiting
// for the next input, the map -> odom transform of the last accepted pose, when the updated
// map is due, and the counters.

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/transform_buffer.hpp"
#include "drl/node/node_config.hpp"
#include "drl/node/node_transforms.hpp"
#include "drl/node/node_update.hpp"
#include "drl/pipeline/update_report.hpp"

namespace drl {

class NodeCoreBase {
 public:
  /// One transform of /tf (or /tf_static with `is_static`). Returns false when it was ignored
  /// (an edge into the map frame) or refused (non-finite, a loop), counted either way.
  bool addTransform(const std::string& parent, const std::string& child, double stamp,
                    const Pose3& parent_from_child, bool is_static) {
    return tf_.add(parent, child, stamp, parent_from_child, is_static, counters_);
  }

  /// The robot's pose in the map, applied at the next processed input. With `stamp` (the time
  /// the pose refers to, e.g. the header of RViz's /initialpose) the pose is carried along the
  /// odometry from then to that input, as AMCL does, so a pose given while the robot drives is
  /// not off by the distance driven; when the transforms do not cover `stamp` (or without
  /// one) it is applied as given.
  void setInitialPose(const Pose3& base_in_map,
                      double stamp = std::numeric_limits<double>::quiet_NaN()) {
    if (!isFinite(base_in_map)) throw Error("node: the initial pose is not finite");
    pending_initial_ = base_in_map;
    pending_initial_stamp_ = stamp;
    ++counters_.initial_poses;
  }

  const NodeCounters& counters() const { return counters_; }
  const NodeConfig& config() const { return config_; }
  const TransformBuffer& transforms() const { return tf_.buffer(); }

 protected:
  explicit NodeCoreBase(const NodeConfig& node) : config_(validated(node)), tf_(node) {}

  /// The pending initial pose, carried to the input whose odometry is `odometry`, once.
  std::optional<Pose3> takeInitialPose(const Pose3& odometry) {
    if (!pending_initial_) return std::nullopt;
    const Pose3 pose = tf_.carryAlongOdometry(*pending_initial_, pending_initial_stamp_, odometry);
    pending_initial_.reset();
    return pose;
  }

  /// After an update at `stamp`: map -> odom of an accepted pose, the counters, and the
  /// NodeUpdate the sink gets (its updated map filled in by the caller when mapDue()).
  NodeUpdate finished(const UpdateReport& report, const Pose3& odometry, double stamp,
                      double arrival) {
    if (report.accepted()) map_to_odom_ = report.pose * odometry.inverse(Eigen::Isometry);
    ++counters_.scans_processed;
    if (report.map_updated) map_changed_ = true;
    return NodeUpdate{report, odometry, map_to_odom_, stamp + config_.transform_tolerance, arrival};
  }

  /// True when the map changed since it was last handed out and map_publish_period has
  /// passed (data time); the caller then hands it out.
  bool mapDue(double stamp) {
    if (!map_changed_ || !(config_.map_publish_period > 0.0) ||
        stamp - last_map_publish_ < config_.map_publish_period)
      return false;
    last_map_publish_ = stamp;
    map_changed_ = false;
    ++counters_.maps_published;
    return true;
  }

  /// Counts a dropped input of `what` ("scan", "cloud") at `stamp` under `counter`.
  void countDrop(std::size_t& counter, const char* what, double stamp, const std::string& why) {
    ++counter;
    counters_.last_problem =
        std::string("dropped the ") + what + " of " + std::to_string(stamp) + " s: " + why;
  }

  NodeConfig config_;
  NodeTransforms tf_;
  NodeCounters counters_;

 private:
  static const NodeConfig& validated(const NodeConfig& n) {
    n.validate();
    return n;
  }

  std::optional<Pose3> pending_initial_;
  double pending_initial_stamp_ = std::numeric_limits<double>::quiet_NaN();
  std::optional<Pose3> map_to_odom_;
  bool map_changed_ = false;
  double last_map_publish_ = -INFINITY;
};

}  // namespace drl
