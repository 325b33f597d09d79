#pragma once
// Parameters of a localization node around the pipeline (drl/node/planar_node_core.hpp,
// spatial_node_core.hpp): the frames of REP 105, how long to wait for transforms, how the map ->
// odom transform is stamped. The names follow AMCL's parameters, so a launch file that ran AMCL can
// run drl_node. Plain data that compiles as C++17: drl_node's ROS file (examples/ros, C++17 because
// of ROS 1's message headers) includes it.

#include <cmath>
#include <cstddef>
#include <string>

#include "drl/core/error.hpp"

namespace drl {

struct NodeConfig {
  std::string global_frame_id = "map";           // the map frame
  std::string odom_frame_id = "odom";            // odometry frame (REP 105)
  std::string base_frame_id = "base_footprint";  // robot base
  /// s: map -> odom is stamped this far after the scan it comes from, so that consumers can
  /// look up poses up to then (AMCL's transform_tolerance, DRL's post-dating).
  double transform_tolerance = 0.1;
  /// s: a scan waits in the queue until the transforms cover all of its beams; once the
  /// newest transform is this much newer than the scan's last beam and the scan still cannot
  /// be assembled, it is dropped (counted and reported, never silently).
  double max_transform_wait = 1.0;
  /// s of transform history kept (older samples are forgotten; bounded memory).
  double transform_history = 10.0;
  /// s: scans of the other lasers older than this relative to the primary are not merged.
  double merge_window = 0.2;
  /// Scans waiting for transforms; beyond it the oldest is dropped.
  std::size_t max_queued_scans = 16;
  /// Recent scans kept per additional laser, to merge the right one into a primary scan
  /// that waited (64: 1.6 s of a 40 Hz laser).
  std::size_t kept_other_scans = 64;
  /// s of data time between two hand-outs of the updated map (NodeUpdate::updated_grid /
  /// updated_cloud) while the map update changes it; 0: never. Converting the map costs about
  /// as much as a copy of it, so it is not done per scan.
  double map_publish_period = 1.0;
  /// s: a transform older than the newest one by more than this means the clock was reset
  /// (a bag played again with --clock, a simulator restarted): the transforms and the queued
  /// scans of the old timeline are dropped (counted in clock_resets) and the node goes on in
  /// the new one. Before, it dropped every scan until the clock came round to the old time.
  double max_time_backwards = 3.0;

  void validate() const {
    if (global_frame_id.empty() || odom_frame_id.empty() || base_frame_id.empty())
      throw Error("node: global_frame_id, odom_frame_id and base_frame_id must not be empty");
    if (global_frame_id == odom_frame_id || odom_frame_id == base_frame_id ||
        global_frame_id == base_frame_id)
      throw Error("node: global_frame_id, odom_frame_id and base_frame_id must differ");
    if (!(transform_tolerance >= 0.0) || !(max_transform_wait > 0.0) ||
        !(transform_history > max_transform_wait) || !(merge_window >= 0.0) ||
        !(map_publish_period >= 0.0) || !std::isfinite(map_publish_period) ||
        !(max_time_backwards > 0.0))
      throw Error(
          "node: transform_tolerance must be >= 0, max_transform_wait > 0, transform_history > "
          "max_transform_wait, merge_window >= 0, map_publish_period finite and >= 0 and "
          "max_time_backwards > 0");
    if (max_queued_scans == 0 || kept_other_scans == 0)
      throw Error("node: max_queued_scans and kept_other_scans must be at least 1");
  }
};

}  // namespace drl
