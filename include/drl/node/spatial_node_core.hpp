#pragma once
// The ROS-free logic of a 6 DoF localization node (drl_node with a point-cloud map,
// examples/ros/; docs/ros.md): the counterpart of PlanarNodeCore for depth cameras and 3D
// lidars (sensor_msgs/PointCloud2), without ROS types.
//
//   - transforms and the initial pose as in the 3 DoF core (NodeCoreBase,
//     drl/node/node_core_base.hpp: bounded, edges into the map frame ignored, the initial pose
//     carried along the odometry from its stamp);
//   - clouds wait in a bounded queue until the transforms cover their stamp (the sensor in the
//     base frame, the base in the odometry frame), then go to the pipeline exactly as
//     drl_localize_3d's replay passes them: the sensor pose to the preprocessor, the cloud in
//     the sensor frame; a cloud the transforms never cover is dropped and counted;
//   - every processed cloud yields the report and the map -> odom transform of the last
//     accepted pose, post-dated by transform_tolerance;
//   - with a map update, the map's points at most every map_publish_period.
//
// Odometry is required (REP 105's odom -> base): a handheld camera without it publishes a
// static identity odom -> base, and the pipeline's motion model then predicts from the poses.
// With the same clouds, transforms and initial pose the poses are drl_localize_3d's
// (tests/test_spatial_node_core.cpp).

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/transform_buffer.hpp"
#include "drl/node/input_queue.hpp"
#include "drl/node/node_config.hpp"
#include "drl/node/node_core_base.hpp"
#include "drl/node/node_update.hpp"
#include "drl/pipeline/configured_spatial_localizer.hpp"
#include "drl/pipeline/spatial_pipeline_config.hpp"
#include "drl/pipeline/update_report.hpp"

namespace drl {

class SpatialNodeCore : public NodeCoreBase {
 public:
  /// `map`: the map's points (with normals when it has them) in the map frame. Throws
  /// drl::Error for parameters the node cannot honour (map.mls_radius: smooth the map
  /// offline with drl_map_smoothing, which needs PCL's MLS).
  SpatialNodeCore(const PointCloud& map, const SpatialPipelineConfig& pipeline,
                  const NodeConfig& node)
      : NodeCoreBase(node),
        localizer_(makeConfiguredSpatialLocalizer(map, checked(pipeline), &map_cache_)),
        queue_(node.max_queued_scans) {}

  /// A cloud measured at `stamp` in frame `frame_id` (points in that frame), copied into the
  /// node's reused buffers: no allocation once the largest cloud has been seen. Non-finite
  /// points (the holes of an organized depth cloud) are left out, as rosbag_to_dataset does.
  /// What preparing the map did with its cache (pipeline.map.cache).
  const MapCacheReport& mapCache() const { return map_cache_; }

  void addCloud(double stamp, const std::string& frame_id, std::span<const Eigen::Vector3f> points,
                double arrival) {
    if (!std::isfinite(stamp)) {
      ++counters_.scans_invalid;
      counters_.last_problem = "cloud from '" + frame_id + "' has a non-finite stamp";
      return;
    }
    if (queue_.full()) drop(counters_.scans_dropped_queue_full, "the cloud queue is full");
    Queued& slot = queue_.push();
    slot.stamp = stamp;
    // Without a leading '/' (tf2's spelling), into the slot's reused string.
    slot.frame_id.assign(frame_id, !frame_id.empty() && frame_id.front() == '/' ? 1 : 0);
    slot.arrival = arrival;
    slot.cloud.clear();
    for (const Eigen::Vector3f& p : points)
      if (p.allFinite()) slot.cloud.points.push_back(p);
  }

  /// Processes every queued cloud the transforms cover, oldest first; sink(const NodeUpdate&)
  /// is called for each. Returns how many were processed.
  template <class Sink>
  std::size_t process(Sink&& sink) {
    std::size_t done = 0;
    if (const std::optional<double> old_after = tf_.takeClockReset())
      while (!queue_.empty() && queue_.front().stamp > *old_after) {
        ++counters_.inputs_dropped_clock_reset;
        queue_.pop();
      }
    while (!queue_.empty()) {
      Queued& q = queue_.front();
      Pose3 sensor_in_base = Pose3::Identity(), odometry;
      try {
        if (q.frame_id != config_.base_frame_id)
          sensor_in_base = tf_.buffer().lookup(config_.base_frame_id, q.frame_id, q.stamp);
        odometry = tf_.odometry(q.stamp);
      } catch (const TransformError& e) {
        if (tf_.gaveUpOn(q.stamp)) {
          drop(counters_.scans_dropped_uncovered, e.what());
          continue;
        }
        break;  // wait for newer transforms
      }
      localizer_.preprocess.setSensorPose(sensor_in_base);
      // As drl_localize_3d sets --initial-pose: at the cloud's stamp.
      if (const std::optional<Pose3> initial = takeInitialPose(odometry))
        localizer_.setPose(*initial, q.stamp);
      report_ = localizer_.update(q.cloud, odometry, q.stamp);
      ++done;
      NodeUpdate u = finished(report_, odometry, q.stamp, q.arrival);
      if (mapDue(q.stamp)) {
        copyMapPoints();
        u.updated_cloud = &published_cloud_;
      }
      queue_.pop();
      sink(u);
    }
    tf_.forgetOld();
    return done;
  }

  std::optional<Pose3> pose() const { return localizer_.pose(); }
  bool lost() const { return localizer_.lost(); }
  void clearPose() { localizer_.clearPose(); }
  std::size_t queued() const { return queue_.size(); }
  ConfiguredSpatialLocalizer& localizer() { return localizer_; }

 private:
  struct Queued {
    double stamp = 0.0, arrival = 0.0;
    std::string frame_id;
    PointCloud cloud;
  };

  static const SpatialPipelineConfig& checked(const SpatialPipelineConfig& c) {
    requireNoMapSmoothing(c, "the node");
    return c;
  }

  /// The map's points back in the map file's frame (double-precision maps keep them
  /// relative to an origin), into a reused cloud.
  void copyMapPoints() {
    const auto& map = localizer_.map();
    const Eigen::Vector3d origin = localizer_.mapOrigin();
    published_cloud_.clear();
    for (const Eigen::Vector3f& p : map.points)
      published_cloud_.points.push_back((p.cast<double>() + origin).cast<float>());
    if (map.hasNormals()) published_cloud_.normals = map.normals;
  }

  void drop(std::size_t& counter, const std::string& why) {
    countDrop(counter, "cloud", queue_.front().stamp, why);
    queue_.pop();
  }

  MapCacheReport map_cache_;  // before localizer_: filled while it is made
  ConfiguredSpatialLocalizer localizer_;
  InputQueue<Queued> queue_;
  UpdateReport report_;
  PointCloud published_cloud_;
};

}  // namespace drl
