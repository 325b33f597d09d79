#pragma once
// The boundary between drl_node's two files. ROS 1's message headers do not compile as C++20
// (they use std::allocator<void>::rebind, removed in C++20) and drl needs C++20, so the ROS
// side (drl_node.cpp, C++17) and the drl side (node_bridge.cpp, C++20, drl::PlanarNodeCore or
// drl::SpatialNodeCore) meet here, in types both standards share: the standard library, Eigen and
// drl's plain NodeConfig.

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <drl/core/laser_scan.hpp>   // C++17-clean: plain data
#include <drl/node/node_config.hpp>  // C++17-clean: plain data
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace drl_node {

using Transform = Eigen::Isometry3d;  // drl::Pose3

/// drl_node's parameters (docs/ros.md), gathered by the ROS side.
struct Settings {
  std::string config_file;      // drl's parameter file, or empty
  std::string parameters_yaml;  // ~parameters from the parameter server as YAML, or empty
  std::string parameters_origin;
  /// ~map_file: a map_server yaml (3 DoF, laser scans) or a .pcd / .ply point map (6 DoF,
  /// point clouds); empty: a 3 DoF node waiting for the map topic.
  std::string map_file;
  /// ~map_cache (overrides map.cache): the prepared map's cache file; "" = next to ~map_file,
  /// "none" = no cache. Without ~map_file (the map topic) only an explicit path caches.
  std::optional<std::string> map_cache;
  drl::NodeConfig node;  // frames, transform waiting, queue (drl/node/node_config.hpp)
  std::size_t lasers = 1;
};

/// A laser scan as sensor_msgs/LaserScan carries it (reused from message to message): drl's
/// own, which is plain data, so the ROS side fills what the node core takes.
using Scan = drl::LaserScan;

/// A point cloud's valid points, in its frame (reused from message to message).
struct Cloud {
  double stamp = 0.0;
  std::string frame_id;
  std::vector<Eigen::Vector3f> points;
};

/// A map_server grid as nav_msgs/OccupancyGrid carries it.
struct Grid {
  double resolution = 0.0;
  Transform origin = Transform::Identity();
  std::uint32_t width = 0, height = 0;
  std::vector<std::int8_t> cells;
};

/// What the ROS side publishes for one processed scan.
struct Update {
  double stamp = 0.0;
  bool accepted = false;
  std::string status, stage;
  int level = 0;  // diagnostic level: 0 OK (accepted), 1 WARN (rejected), 2 ERROR (lost)
  Transform pose = Transform::Identity();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  bool has_map_to_odom = false;
  Transform map_to_odom = Transform::Identity();
  double map_to_odom_stamp = 0.0;
  bool global_ran = false;
  std::vector<Transform> hypotheses;
  double arrival = 0.0;         // the ROS side's wall clock when the scan arrived
  double update_seconds = 0.0;  // the pipeline's own time for this scan (timings.total)
  std::vector<std::pair<std::string, std::string>> diagnostics;
  /// The updated map when it is due (NodeConfig::map_publish_period), else null: a grid in
  /// 3 DoF, the map's points in 6 DoF.
  const Grid* updated_grid = nullptr;
  const std::vector<Eigen::Vector3f>* updated_points = nullptr;
};

struct Summary {
  std::size_t processed = 0, accepted = 0, dropped_uncovered = 0, dropped_queue_full = 0;
  std::size_t invalid_scans = 0, queued = 0;
  std::string last_problem;
};

/// drl::PlanarNodeCore or drl::SpatialNodeCore behind a firewall. Every method throws
/// std::exception (drl::Error) with a message naming the file, key or value on bad input.
class Bridge {
 public:
  explicit Bridge(const Settings& settings);
  ~Bridge();
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  /// True for a point-cloud map: the node takes clouds (addCloud), not scans.
  bool spatial() const;
  bool hasMap() const;
  void setMap(const Grid& grid, const std::string& source);
  /// False when the transform was ignored or refused (counted, see summary()).
  bool addTransform(const std::string& parent, const std::string& child, double stamp,
                    const Transform& parent_from_child, bool is_static);
  /// `stamp` <= 0: apply as given (no time to carry it from).
  void setInitialPose(const Transform& base_in_map, double stamp = 0.0);
  void addScan(std::size_t laser, const Scan& scan, double arrival);
  void addCloud(const Cloud& cloud, double arrival);
  void process(const std::function<void(const Update&)>& publish);
  Summary summary() const;
  /// The last dropped scan, refused transform or invalid input, in words (empty: none yet).
  const std::string& lastProblem() const;
  std::string globalMethod() const;
  /// What preparing the map did with its cache, in words ("" without a cache), and whether it
  /// is worth a warning (a damaged cache or one that could not be written).
  std::string mapCacheSummary(bool& warn) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drl_node
