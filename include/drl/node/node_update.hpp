#pragma once
// What a node core (drl/node/planar_node_core.hpp, spatial_node_core.hpp) reports: one
// processed scan or cloud, and the counters of what it did with its input, for diagnostics.

#include <cstddef>
#include <optional>
#include <string>

#include "drl/core/occupancy_grid.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/core/pose.hpp"
#include "drl/pipeline/update_report.hpp"

namespace drl {

/// What one processed scan or cloud produced (valid during the sink call).
struct NodeUpdate {
  const UpdateReport& report;
  Pose3 odometry = Pose3::Identity();  // base in the odometry frame at report.stamp
  /// The map -> odom transform of the last accepted pose (this input's when it was accepted);
  /// absent until a pose has been accepted.
  std::optional<Pose3> map_to_odom;
  double map_to_odom_stamp = 0.0;  // report.stamp + transform_tolerance
  double arrival = 0.0;            // the caller's clock when the input was added
  /// The map as the map update has made it, when it changed and NodeConfig::map_publish_period
  /// has passed since it was last given (3 DoF: a map_server grid; 6 DoF: the map points in
  /// the map file's frame); null otherwise.
  const OccupancyGrid* updated_grid = nullptr;
  const PointCloud* updated_cloud = nullptr;
};

/// What the node did with its input. "Scans" are clouds in the 6 DoF core.
struct NodeCounters {
  std::size_t scans_processed = 0;
  std::size_t scans_dropped_uncovered = 0;  // the transforms never covered them
  std::size_t scans_dropped_queue_full = 0;
  std::size_t scans_invalid = 0;       // malformed scans (non-finite angles, ...)
  std::size_t transforms_ignored = 0;  // edges into the map frame
  std::size_t transforms_invalid = 0;  // non-finite, or a loop in the tree
  std::size_t initial_poses = 0;
  std::size_t maps_published = 0;  // updated maps handed out (NodeUpdate::updated_*)
  std::size_t clock_resets = 0;    // the clock jumped back (NodeConfig::max_time_backwards)
  std::size_t inputs_dropped_clock_reset = 0;  // queued inputs of the old timeline
  std::string last_problem;  // the last drop, invalid input or ignored edge, in words
};

}  // namespace drl
