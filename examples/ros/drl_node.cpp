// drl_node: drl's localization as a ROS 1 node, a drop-in for AMCL (or DRL's node) in an
// existing launch file (docs/ros.md, drl_node.launch). 3 DoF from laser scans in a map_server
// grid; 6 DoF from point clouds when ~map_file is a .pcd or .ply point map.
//
// Subscribes: 3 DoF: scan (sensor_msgs/LaserScan; more lasers: ~extra_scan_topics) and map
//   (nav_msgs/OccupancyGrid, latched, as map_server publishes it) unless ~map_file is set;
//   6 DoF: cloud (sensor_msgs/PointCloud2, float32 or float64 x, y, z; organized or not).
//   Both: /tf, /tf_static, initialpose (geometry_msgs/PoseWithCovarianceStamped, RViz's
//   "2D Pose Estimate").
// Publishes: amcl_pose (geometry_msgs/PoseWithCovarianceStamped, with drl's covariance),
//   the map -> odom transform on /tf (post-dated by ~transform_tolerance), particlecloud
//   (geometry_msgs/PoseArray: the global stage's hypotheses when it ran), /diagnostics
//   (status, metrics, per-stage times, queue and latency), and with a map update
//   (map_update.mode) map_updated, latched, at most every ~map_publish_period s of data time
//   (nav_msgs/OccupancyGrid in 3 DoF, sensor_msgs/PointCloud2 of the map points in 6 DoF).
// Parameters: ~config_file (drl's parameter file, the one drl_localize --config or
//   drl_localize_3d --config reads) and/or ~parameters (the same sections on the parameter
//   server, e.g. `rosparam load params.yaml /drl_node/parameters`; applied after the file);
//   ~map_file; AMCL's ~global_frame_id, ~odom_frame_id, ~base_frame_id, ~transform_tolerance,
//   ~tf_broadcast, ~initial_pose_x / _y / _a; drl's ~initial_pose_z / _roll / _pitch (6 DoF),
//   ~max_transform_wait, ~transform_history, ~merge_window, ~max_queued_scans,
//   ~extra_scan_topics, ~map_publish_period, ~max_time_backwards. Unknown private parameters and
//   unknown keys are errors.
//
// The logic (queueing, transforms, initial pose, map -> odom) is drl::PlanarNodeCore or
// drl::SpatialNodeCore, which have no ROS type. This file is C++17 (ROS 1's message headers do not
// compile as C++20): it converts messages to the types of node_bridge.hpp and publishes;
// node_bridge.cpp (C++20) holds the core.
//
// Exit codes: 0 after a normal shutdown, 2 on bad parameters or a bad map (message on stderr).

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/transform_broadcaster.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "node_bridge.hpp"

namespace {

using drl_node::Transform;

// --- Message conversions ---------------------------------------------------------------------

/// Seconds of a ROS time, rounded once (sec + nsec in long double, then to double): as close as
/// a double gets to the decimal stamps tools/rosbag_to_dataset writes.
double seconds(const ros::Time& t) {
  return static_cast<double>(static_cast<long double>(t.sec) +
                             static_cast<long double>(t.nsec) * 1e-9L);
}
ros::Time rosTime(double s) {
  ros::Time t;
  t.fromSec(s);
  return t;
}

/// A non-normalisable quaternion gives a non-finite transform, which drl refuses.
Transform fromMsg(double x, double y, double z, const geometry_msgs::Quaternion& q) {
  Eigen::Quaterniond r(q.w, q.x, q.y, q.z);
  const double n = r.norm();
  if (!(n > 1e-9) || !std::isfinite(n)) r.coeffs().setConstant(NAN);
  Transform t = Transform::Identity();
  t.linear() = r.normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}
Transform fromMsg(const geometry_msgs::Transform& t) {
  return fromMsg(t.translation.x, t.translation.y, t.translation.z, t.rotation);
}
Transform fromMsg(const geometry_msgs::Pose& p) {
  return fromMsg(p.position.x, p.position.y, p.position.z, p.orientation);
}
geometry_msgs::Quaternion toQuaternion(const Transform& t) {
  const Eigen::Quaterniond q(t.linear());
  geometry_msgs::Quaternion m;
  m.x = q.x();
  m.y = q.y();
  m.z = q.z();
  m.w = q.w();
  return m;
}
/// A message's x, y, z (geometry_msgs::Point or Vector3) from the translation of `t`.
template <class Xyz>
Xyz toXyz(const Transform& t) {
  Xyz v;
  v.x = t.translation().x();
  v.y = t.translation().y();
  v.z = t.translation().z();
  return v;
}
geometry_msgs::Pose toPoseMsg(const Transform& t) {
  geometry_msgs::Pose m;
  m.position = toXyz<geometry_msgs::Point>(t);
  m.orientation = toQuaternion(t);
  return m;
}
geometry_msgs::Transform toTransformMsg(const Transform& t) {
  geometry_msgs::Transform m;
  m.translation = toXyz<geometry_msgs::Vector3>(t);
  m.rotation = toQuaternion(t);
  return m;
}
std::string withoutSlash(const std::string& frame) {
  return !frame.empty() && frame.front() == '/' ? frame.substr(1) : frame;
}

/// The valid points of a PointCloud2 (float32 or float64 x, y, z at any offsets, any point
/// step, organized or not) into `out`, reusing its buffer. Returns the reason when the message
/// cannot be read (missing fields, sizes that do not add up, big-endian data), else null.
const char* readPoints(const sensor_msgs::PointCloud2& m, std::vector<Eigen::Vector3f>& out) {
  out.clear();
  int offset[3] = {-1, -1, -1};
  std::uint8_t type = 0;
  for (const sensor_msgs::PointField& f : m.fields) {
    const int axis = f.name == "x" ? 0 : f.name == "y" ? 1 : f.name == "z" ? 2 : -1;
    if (axis < 0) continue;
    if (f.datatype != sensor_msgs::PointField::FLOAT32 &&
        f.datatype != sensor_msgs::PointField::FLOAT64)
      return "has x, y or z fields that are not float32 or float64";
    if (type != 0 && f.datatype != type) return "mixes float32 and float64 coordinates";
    type = f.datatype;
    offset[axis] = static_cast<int>(f.offset);
  }
  if (offset[0] < 0 || offset[1] < 0 || offset[2] < 0) return "has no x, y and z fields";
  if (m.is_bigendian) return "is big-endian";
  const std::size_t size = type == sensor_msgs::PointField::FLOAT32 ? 4 : 8;
  for (const int o : offset)
    if (static_cast<std::size_t>(o) + size > m.point_step) return "has fields beyond point_step";
  if (static_cast<std::uint64_t>(m.width) * m.point_step > m.row_step ||
      static_cast<std::uint64_t>(m.row_step) * m.height > m.data.size())
    return "is shorter than width, height, point_step and row_step say";
  out.reserve(static_cast<std::size_t>(m.width) * m.height);
  for (std::uint32_t r = 0; r < m.height; ++r) {
    const std::uint8_t* row = m.data.data() + static_cast<std::size_t>(r) * m.row_step;
    for (std::uint32_t c = 0; c < m.width; ++c) {
      const std::uint8_t* p = row + static_cast<std::size_t>(c) * m.point_step;
      Eigen::Vector3f v;
      for (int a = 0; a < 3; ++a) {
        if (size == 4) {
          float f;
          std::memcpy(&f, p + offset[a], 4);
          v[a] = f;
        } else {
          double d;
          std::memcpy(&d, p + offset[a], 8);
          v[a] = static_cast<float>(d);
        }
      }
      if (v.allFinite()) out.push_back(v);  // the holes of an organized cloud are NaN
    }
  }
  return nullptr;
}

/// A parameter-server value as YAML, for drl's parameter reader (which names bad keys).
YAML::Node toYaml(XmlRpc::XmlRpcValue& v, const std::string& path) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return YAML::Node(static_cast<bool>(v) ? "true" : "false");
    case XmlRpc::XmlRpcValue::TypeInt:
      return YAML::Node(std::to_string(static_cast<int>(v)));
    case XmlRpc::XmlRpcValue::TypeDouble: {
      char text[32];
      std::snprintf(text, sizeof text, "%.17g", static_cast<double>(v));
      return YAML::Node(std::string(text));
    }
    case XmlRpc::XmlRpcValue::TypeString:
      return YAML::Node(static_cast<std::string>(v));
    case XmlRpc::XmlRpcValue::TypeArray: {
      YAML::Node seq(YAML::NodeType::Sequence);
      for (int k = 0; k < v.size(); ++k)
        seq.push_back(toYaml(v[k], path + "[" + std::to_string(k) + "]"));
      return seq;
    }
    case XmlRpc::XmlRpcValue::TypeStruct: {
      YAML::Node map(YAML::NodeType::Map);
      for (auto& entry : v)
        map[entry.first] =
            toYaml(entry.second, path.empty() ? entry.first : path + "." + entry.first);
      return map;
    }
    default:
      throw std::runtime_error("ROS parameter '" + path + "' has a type drl does not read");
  }
}

// --- The node ----------------------------------------------------------------------------------

class DrlNode {
 public:
  DrlNode() : pnh_("~") {
    checkParameterNames();
    drl_node::Settings s;
    pnh_.param("config_file", s.config_file, s.config_file);
    if (pnh_.hasParam("parameters")) {
      XmlRpc::XmlRpcValue value;
      pnh_.getParam("parameters", value);
      YAML::Emitter text;
      text << toYaml(value, "");
      s.parameters_yaml = text.c_str();
      s.parameters_origin = "ROS parameter " + pnh_.resolveName("parameters");
    }
    pnh_.param("global_frame_id", s.node.global_frame_id, s.node.global_frame_id);
    pnh_.param("odom_frame_id", s.node.odom_frame_id, s.node.odom_frame_id);
    pnh_.param("base_frame_id", s.node.base_frame_id, s.node.base_frame_id);
    pnh_.param("transform_tolerance", s.node.transform_tolerance, s.node.transform_tolerance);
    pnh_.param("max_transform_wait", s.node.max_transform_wait, s.node.max_transform_wait);
    pnh_.param("transform_history", s.node.transform_history, s.node.transform_history);
    pnh_.param("merge_window", s.node.merge_window, s.node.merge_window);
    int queued = static_cast<int>(s.node.max_queued_scans);
    pnh_.param("max_queued_scans", queued, queued);
    if (queued < 1) throw std::runtime_error("~max_queued_scans must be at least 1");
    s.node.max_queued_scans = static_cast<std::size_t>(queued);
    pnh_.param("map_publish_period", s.node.map_publish_period, s.node.map_publish_period);
    pnh_.param("max_time_backwards", s.node.max_time_backwards, s.node.max_time_backwards);
    pnh_.param("tf_broadcast", tf_broadcast_, true);
    std::vector<std::string> extra;
    pnh_.param("extra_scan_topics", extra, extra);
    s.lasers = 1 + extra.size();
    global_frame_ = s.node.global_frame_id;
    odom_frame_ = s.node.odom_frame_id;
    base_frame_ = s.node.base_frame_id;
    pnh_.param("map_file", s.map_file, s.map_file);
    std::string map_cache;
    if (pnh_.getParam("map_cache", map_cache)) s.map_cache = map_cache;
    bridge_ = std::make_unique<drl_node::Bridge>(s);
    logMapCache();
    const bool spatial = bridge_->spatial();

    pose_pub_ = nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("amcl_pose", 2, true);
    hypotheses_pub_ = nh_.advertise<geometry_msgs::PoseArray>("particlecloud", 2, true);
    diagnostics_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
    if (spatial)
      map_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("map_updated", 1, true);
    else
      map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("map_updated", 1, true);

    if (!bridge_->hasMap()) {
      map_sub_ = nh_.subscribe("map", 1, &DrlNode::onMap, this);
      ROS_INFO("drl_node: waiting for the map on %s", nh_.resolveName("map").c_str());
    }
    // AMCL's planar initial pose, and the three more values of a 6 DoF one (ZYX angles).
    double x = 0, y = 0, z = 0, roll = 0, pitch = 0, a = 0;
    bool given = false;
    for (const auto& [name, value] : {std::pair<const char*, double*>{"initial_pose_x", &x},
                                      {"initial_pose_y", &y},
                                      {"initial_pose_z", &z},
                                      {"initial_pose_roll", &roll},
                                      {"initial_pose_pitch", &pitch},
                                      {"initial_pose_a", &a}})
      given = pnh_.getParam(name, *value) || given;
    if (given) {
      const Eigen::Quaterniond q = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
      Transform t = Transform::Identity();
      t.linear() = q.toRotationMatrix();
      t.translation() = Eigen::Vector3d(x, y, z);
      bridge_->setInitialPose(t);
    }

    tf_sub_ = nh_.subscribe("/tf", 1000, &DrlNode::onTf, this);
    tf_static_sub_ = nh_.subscribe("/tf_static", 100, &DrlNode::onTfStatic, this);
    initial_sub_ = nh_.subscribe("initialpose", 2, &DrlNode::onInitialPose, this);
    if (spatial) {
      cloud_sub_ = nh_.subscribe("cloud", 4, &DrlNode::onCloud, this);
      ROS_INFO("drl_node: ready, 6 DoF (cloud topic %s, global stage %s)",
               nh_.resolveName("cloud").c_str(), bridge_->globalMethod().c_str());
      return;
    }
    scan_subs_.push_back(nh_.subscribe<sensor_msgs::LaserScan>(
        "scan", 10, [this](const sensor_msgs::LaserScan::ConstPtr& m) { onScan(0, *m); }));
    for (std::size_t k = 0; k < extra.size(); ++k) {
      scan_subs_.push_back(nh_.subscribe<sensor_msgs::LaserScan>(
          extra[k], 10,
          [this, k](const sensor_msgs::LaserScan::ConstPtr& m) { onScan(k + 1, *m); }));
    }
    ROS_INFO("drl_node: ready, 3 DoF (scan topic %s, global stage %s)",
             nh_.resolveName("scan").c_str(), bridge_->globalMethod().c_str());
  }

  /// One summary line on stdout (the ROS graph test reads it).
  void printSummary() const {
    std::vector<double> l(latencies_.begin(), latencies_.begin() + static_cast<long>(timed_));
    std::vector<double> u(update_times_.begin(), update_times_.begin() + static_cast<long>(timed_));
    std::sort(l.begin(), l.end());
    std::sort(u.begin(), u.end());
    const auto median = [](const std::vector<double>& v) {
      return v.empty() ? 0.0 : v[v.size() / 2];
    };
    const auto at = [&](double q) {
      return l.empty() ? 0.0
                       : l[std::min(l.size() - 1,
                                    static_cast<std::size_t>(q * static_cast<double>(l.size())))];
    };
    const drl_node::Summary c = bridge_->summary();
    std::printf(
        "drl_node: %zu %s processed, %zu accepted, %zu dropped (transforms never covered %zu, "
        "queue full %zu), %zu invalid, %zu still queued; latency %s -> pose median %.3f ms, "
        "p95 %.3f ms over the last %zu (of it the pipeline's update: median %.3f ms; the rest is "
        "waiting for the odometry that covers the %s)\n",
        c.processed, bridge_->spatial() ? "clouds" : "scans", c.accepted,
        c.dropped_uncovered + c.dropped_queue_full, c.dropped_uncovered, c.dropped_queue_full,
        c.invalid_scans, c.queued, bridge_->spatial() ? "cloud" : "scan", at(0.5) * 1e3,
        at(0.95) * 1e3, l.size(), median(u) * 1e3,
        bridge_->spatial() ? "cloud's stamp" : "scan's last beam");
    std::fflush(stdout);
  }

 private:
  /// Every private parameter must be one drl_node reads (a typo would otherwise be ignored).
  void checkParameterNames() const {
    static const std::set<std::string> known = {
        "config_file",         "parameters",         "map_file",
        "global_frame_id",     "odom_frame_id",      "base_frame_id",
        "transform_tolerance", "max_transform_wait", "transform_history",
        "merge_window",        "max_queued_scans",   "tf_broadcast",
        "extra_scan_topics",   "initial_pose_x",     "initial_pose_y",
        "initial_pose_a",      "initial_pose_z",     "initial_pose_roll",
        "initial_pose_pitch",  "map_publish_period", "map_cache",
        "max_time_backwards"};
    std::vector<std::string> names;
    if (!ros::param::getParamNames(names)) return;
    const std::string prefix = pnh_.getNamespace() + "/";
    for (const std::string& name : names) {
      if (name.rfind(prefix, 0) != 0) continue;
      const std::string key = name.substr(prefix.size());
      if (!known.count(key.substr(0, key.find('/'))))
        throw std::runtime_error("unknown parameter '" + name + "'");
    }
  }

  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& m) {
    try {
      drl_node::Grid g;
      g.resolution = m->info.resolution;
      g.origin = fromMsg(m->info.origin);
      g.width = m->info.width;
      g.height = m->info.height;
      g.cells.assign(m->data.begin(), m->data.end());
      bridge_->setMap(g, "map topic " + map_sub_.getTopic());
      ROS_INFO("drl_node: map of %u x %u cells of %.3f m", g.width, g.height, g.resolution);
      logMapCache();
    } catch (const std::exception& e) {
      ROS_ERROR("drl_node: map refused: %s", e.what());
    }
  }

  /// A damaged or unwritable cache only costs start-up time, but is worth a warning.
  void logMapCache() const {
    bool warn = false;
    const std::string what = bridge_->mapCacheSummary(warn);
    if (what.empty()) return;
    if (warn) {
      ROS_WARN("drl_node: %s", what.c_str());
    } else {
      ROS_INFO("drl_node: %s", what.c_str());
    }
  }

  void onTf(const tf2_msgs::TFMessage::ConstPtr& m) { addTransforms(*m, false); }
  void onTfStatic(const tf2_msgs::TFMessage::ConstPtr& m) { addTransforms(*m, true); }
  void addTransforms(const tf2_msgs::TFMessage& m, bool is_static) {
    for (const auto& t : m.transforms)
      bridge_->addTransform(t.header.frame_id, t.child_frame_id, seconds(t.header.stamp),
                            fromMsg(t.transform), is_static);
    processAndPublish();
  }

  void onInitialPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
    const std::string frame = withoutSlash(m->header.frame_id);
    if (!frame.empty() && frame != global_frame_) {
      ROS_WARN("drl_node: initial pose in frame '%s' ignored (expected '%s')", frame.c_str(),
               global_frame_.c_str());
      return;
    }
    const Transform pose = fromMsg(m->pose.pose);
    try {
      bridge_->setInitialPose(pose, seconds(m->header.stamp));
    } catch (const std::exception& e) {
      ROS_WARN("drl_node: initial pose ignored: %s", e.what());
      return;
    }
    ROS_INFO("drl_node: initial pose %.3f %.3f %.3f", pose.translation().x(),
             pose.translation().y(), std::atan2(pose.linear()(1, 0), pose.linear()(0, 0)));
  }

  void onScan(std::size_t laser, const sensor_msgs::LaserScan& m) {
    const double arrival = ros::WallTime::now().toSec();
    drl_node::Scan& s = scan_;
    s.stamp = seconds(m.header.stamp);
    s.receive_time = ros::Time::now().toSec();
    s.frame_id = m.header.frame_id;
    s.angle_min = m.angle_min;
    s.angle_max = m.angle_max;
    s.angle_increment = m.angle_increment;
    s.time_increment = m.time_increment;
    s.scan_time = m.scan_time;
    s.range_min = m.range_min;
    s.range_max = m.range_max;
    s.ranges.assign(m.ranges.begin(), m.ranges.end());
    s.intensities.assign(m.intensities.begin(), m.intensities.end());
    bridge_->addScan(laser, s, arrival);
    processAndPublish();
  }

  void onCloud(const sensor_msgs::PointCloud2::ConstPtr& m) {
    const double arrival = ros::WallTime::now().toSec();
    cloud_.stamp = seconds(m->header.stamp);
    cloud_.frame_id = m->header.frame_id;
    if (const char* why = readPoints(*m, cloud_.points)) {
      ROS_WARN_THROTTLE(5.0, "drl_node: cloud on %s %s; ignored", cloud_sub_.getTopic().c_str(),
                        why);
      return;
    }
    bridge_->addCloud(cloud_, arrival);
    processAndPublish();
  }

  void processAndPublish() {
    bridge_->process([this](const drl_node::Update& u) { publish(u); });
    const std::string& problem = bridge_->lastProblem();
    if (problem != last_problem_) {
      last_problem_ = problem;
      ROS_WARN("drl_node: %s", last_problem_.c_str());
    }
  }

  void publish(const drl_node::Update& u) {
    const ros::Time stamp = rosTime(u.stamp);
    if (u.accepted) {
      geometry_msgs::PoseWithCovarianceStamped p;
      p.header.stamp = stamp;
      p.header.frame_id = global_frame_;
      p.pose.pose = toPoseMsg(u.pose);
      // drl's covariance order (x, y, z, roll, pitch, yaw) is ROS's (x, y, z, rotation about
      // X, Y, Z), row-major.
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c)
          p.pose.covariance[static_cast<std::size_t>(r * 6 + c)] = u.covariance(r, c);
      pose_pub_.publish(p);
    }
    if (u.has_map_to_odom && tf_broadcast_) {
      geometry_msgs::TransformStamped t;
      t.header.stamp = rosTime(u.map_to_odom_stamp);
      t.header.frame_id = global_frame_;
      t.child_frame_id = odom_frame_;
      t.transform = toTransformMsg(u.map_to_odom);
      broadcaster_.sendTransform(t);
    }
    if (u.global_ran) {
      geometry_msgs::PoseArray a;
      a.header.stamp = stamp;
      a.header.frame_id = global_frame_;
      for (const Transform& h : u.hypotheses) a.poses.push_back(toPoseMsg(h));
      hypotheses_pub_.publish(a);
    }
    if (u.updated_grid) publishMap(*u.updated_grid, stamp);
    if (u.updated_points) publishMap(*u.updated_points, stamp);
    const double latency = ros::WallTime::now().toSec() - u.arrival;
    latencies_[next_timed_] = latency;
    update_times_[next_timed_] = u.update_seconds;
    next_timed_ = (next_timed_ + 1) % latencies_.size();
    timed_ = std::min(timed_ + 1, latencies_.size());

    diagnostic_msgs::DiagnosticArray d;
    d.header.stamp = stamp;
    diagnostic_msgs::DiagnosticStatus s;
    s.name = "drl_node: localization";
    s.hardware_id = base_frame_;
    s.level = u.level == 0   ? diagnostic_msgs::DiagnosticStatus::OK
              : u.level == 2 ? diagnostic_msgs::DiagnosticStatus::ERROR
                             : diagnostic_msgs::DiagnosticStatus::WARN;
    s.message = u.status;
    for (const auto& kv : u.diagnostics) {
      diagnostic_msgs::KeyValue v;
      v.key = kv.first;
      v.value = kv.second;
      s.values.push_back(v);
    }
    diagnostic_msgs::KeyValue v;
    v.key = "latency scan -> pose (ms)";
    char text[32];
    std::snprintf(text, sizeof text, "%.3f", latency * 1e3);
    v.value = text;
    s.values.push_back(v);
    d.status.push_back(s);
    diagnostics_pub_.publish(d);
  }

  void publishMap(const drl_node::Grid& g, const ros::Time& stamp) {
    nav_msgs::OccupancyGrid m;
    m.header.stamp = stamp;
    m.header.frame_id = global_frame_;
    m.info.map_load_time = stamp;
    m.info.resolution = static_cast<float>(g.resolution);
    m.info.width = g.width;
    m.info.height = g.height;
    m.info.origin = toPoseMsg(g.origin);
    m.data.assign(g.cells.begin(), g.cells.end());
    map_pub_.publish(m);
  }
  void publishMap(const std::vector<Eigen::Vector3f>& points, const ros::Time& stamp) {
    sensor_msgs::PointCloud2 m;
    m.header.stamp = stamp;
    m.header.frame_id = global_frame_;
    sensor_msgs::PointCloud2Modifier modifier(m);
    modifier.setPointCloud2FieldsByString(1, "xyz");
    modifier.resize(points.size());
    sensor_msgs::PointCloud2Iterator<float> x(m, "x"), y(m, "y"), z(m, "z");
    for (const Eigen::Vector3f& p : points) {
      *x = p.x();
      *y = p.y();
      *z = p.z();
      ++x;
      ++y;
      ++z;
    }
    map_pub_.publish(m);
  }

  ros::NodeHandle nh_, pnh_;
  std::string global_frame_, odom_frame_, base_frame_;
  bool tf_broadcast_ = true;
  std::unique_ptr<drl_node::Bridge> bridge_;
  drl_node::Scan scan_;    // reused for every message
  drl_node::Cloud cloud_;  // reused for every message
  ros::Publisher pose_pub_, hypotheses_pub_, diagnostics_pub_, map_pub_;
  ros::Subscriber map_sub_, tf_sub_, tf_static_sub_, initial_sub_, cloud_sub_;
  std::vector<ros::Subscriber> scan_subs_;
  tf2_ros::TransformBroadcaster broadcaster_;
  // s, of the last 4096 scans (rings: no allocation per scan)
  std::vector<double> latencies_ = std::vector<double>(4096),
                      update_times_ = std::vector<double>(4096);
  std::size_t next_timed_ = 0, timed_ = 0;
  std::string last_problem_;
};

}  // namespace

int main(int argc, char** argv) {
  // Line-buffered even into a file or pipe (launch files, supervisors): a log line is there
  // when it happened, not when the buffer fills.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  ros::init(argc, argv, "drl_node");
  std::unique_ptr<DrlNode> node;
  try {
    node = std::make_unique<DrlNode>();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drl_node: %s\n", e.what());
    return 2;
  }
  ros::spin();
  node->printSummary();
  return 0;
}
