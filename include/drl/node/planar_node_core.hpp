#pragma once
// The ROS-free logic of a 3 DoF localization node (drl_node, examples/ros/; docs/ros.md): what
// AMCL and DRL's node do between the messages and the pipeline, without ROS types, so that a
// ROS 1 node, a ROS 2 node or a test can drive it the same way.
//
//   - transforms (/tf, /tf_static) go into a bounded TransformBuffer; edges into the map frame
//     and the node's own map -> odom are ignored, so the tree never loops;
//   - scans wait in a bounded queue until the transforms cover every beam, then are assembled
//     (de-skewed, other lasers merged) exactly as drl_localize's replay assembles them, and
//     passed to the pipeline with the odometry at their reference time; a scan the transforms
//     never cover is dropped and counted with the reason;
//   - an initial pose (RViz's "2D Pose Estimate") is applied at the next scan, carried along
//     the odometry from its stamp to that scan;
//   - every processed scan yields the report and the map -> odom transform of the last
//     accepted pose, stamped transform_tolerance after the scan (AMCL and DRL post-date it).
//
// With the same scans, transforms and initial pose, the poses are drl_localize's
// (tests/test_node_core.cpp replays the Jarvis bag message by message).

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/laser_scan.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/transform_buffer.hpp"
#include "drl/node/node_config.hpp"
#include "drl/pipeline/configured_planar_localizer.hpp"
#include "drl/pipeline/planar_pipeline_config.hpp"
#include "drl/pipeline/update_report.hpp"
#include "drl/sensors/scan_assembler.hpp"

namespace drl {

/// What one processed scan produced (valid during the sink call).
struct NodeUpdate {
  const UpdateReport& report;
  Pose3 odometry = Pose3::Identity();  // base in the odometry frame at report.stamp
  /// The map -> odom transform of the last accepted pose (this scan's when it was accepted);
  /// absent until a pose has been accepted.
  std::optional<Pose3> map_to_odom;
  double map_to_odom_stamp = 0.0;  // report.stamp + transform_tolerance
  double arrival = 0.0;            // the caller's clock when the scan was added
};

/// What the node did with its input, for diagnostics.
struct NodeCounters {
  std::size_t scans_processed = 0;
  std::size_t scans_dropped_uncovered = 0;  // the transforms never covered them
  std::size_t scans_dropped_queue_full = 0;
  std::size_t scans_invalid = 0;       // malformed scans (non-finite angles, ...)
  std::size_t transforms_ignored = 0;  // edges into the map frame
  std::size_t transforms_invalid = 0;  // non-finite, or a loop in the tree
  std::size_t initial_poses = 0;
  std::string last_problem;  // the last drop, invalid input or ignored edge, in words
};

class PlanarNodeCore {
 public:
  /// `lasers`: how many scan streams feed the node; stream 0 paces the updates, the others
  /// are merged into its scans (drl_localize's repeated --scan-topic).
  PlanarNodeCore(const OccupancyGrid& map, const PlanarPipelineConfig& pipeline,
                 const NodeConfig& node, std::size_t lasers = 1)
      : config_(node),
        pipeline_(pipeline),
        assembler_(assemblyConfig(pipeline, node)),
        localizer_(std::make_unique<RuntimePlanarLocalizer>(map, pipeline)),
        queue_(node.max_queued_scans),
        others_(lasers > 0 ? lasers - 1 : 0, RecentScans(node.kept_other_scans)),
        other_choice_(others_.size(), nullptr) {
    node.validate();
    if (lasers == 0) throw Error("node: at least one laser");
  }

  /// A new map (e.g. a latched /map message): the pipeline is rebuilt for it, the pose kept.
  void setMap(const OccupancyGrid& map) {
    const std::optional<Pose3> pose = this->pose();
    auto next = std::make_unique<RuntimePlanarLocalizer>(map, pipeline_);
    localizer_ = std::move(next);
    if (pose && last_stamp_) localizer_->visit([&](auto& l) { l.setPose(*pose, *last_stamp_); });
  }

  /// One transform of /tf (or /tf_static with `is_static`). Returns false when it was ignored
  /// (an edge into the map frame) or refused (non-finite, a loop), counted either way.
  bool addTransform(const std::string& parent, const std::string& child, double stamp,
                    const Pose3& parent_from_child, bool is_static) {
    const std::string p = TransformBuffer::normalize(parent);
    const std::string c = TransformBuffer::normalize(child);
    // Edges into the map frame (another localizer's, or a recording's) and the node's own
    // map -> odom would re-parent the tree it publishes into; the pipeline needs neither.
    if (c == config_.global_frame_id ||
        (p == config_.global_frame_id && c == config_.odom_frame_id)) {
      ++counters_.transforms_ignored;
      counters_.last_problem = "ignored transform " + p + " -> " + c + " (the map frame's)";
      return false;
    }
    try {
      if (is_static) {
        tf_.setStatic(p, c, parent_from_child);
      } else {
        tf_.add(p, c, stamp, parent_from_child);
        if (!(stamp <= newest_transform_)) newest_transform_ = stamp;
      }
      return true;
    } catch (const TransformError& e) {
      ++counters_.transforms_invalid;
      counters_.last_problem = e.what();
      return false;
    }
  }

  /// The robot's pose in the map, applied at the next processed scan. With `stamp` (the time
  /// the pose refers to, e.g. the header of RViz's /initialpose) the pose is carried along the
  /// odometry from then to that scan, as AMCL does, so a pose given while the robot drives is
  /// not off by the distance driven; when the transforms do not cover `stamp` (or without
  /// one) it is applied as given.
  void setInitialPose(const Pose3& base_in_map,
                      double stamp = std::numeric_limits<double>::quiet_NaN()) {
    if (!isFinite(base_in_map)) throw Error("node: the initial pose is not finite");
    pending_initial_ = base_in_map;
    pending_initial_stamp_ = stamp;
    ++counters_.initial_poses;
  }

  /// A scan of stream `laser`, copied into the node's reused buffers (no allocation once
  /// the largest scan has been seen). Malformed scans are counted and left out.
  void addScan(std::size_t laser, const LaserScan& scan, double arrival) {
    if (laser > others_.size()) throw Error("node: no laser stream " + std::to_string(laser));
    if (const char* why = malformed(scan)) {
      ++counters_.scans_invalid;
      counters_.last_problem = std::string("scan from '") + scan.frame_id + "' " + why;
      return;
    }
    if (laser > 0) {
      others_[laser - 1].push(scan);
      return;
    }
    if (queued_ == queue_.size())
      drop(counters_.scans_dropped_queue_full, "the scan queue is full");
    Queued& slot = queue_[(head_ + queued_) % queue_.size()];
    slot.scan = scan;
    slot.arrival = arrival;
    ++queued_;
  }

  /// Processes every queued scan the transforms cover, oldest first; sink(const NodeUpdate&)
  /// is called for each. Returns how many were processed.
  template <class Sink>
  std::size_t process(Sink&& sink) {
    std::size_t done = 0;
    while (queued_ > 0) {
      Queued& q = queue_[head_];
      Pose3 odometry;
      double reference = 0.0;
      try {
        chooseOtherScans(q.scan.stamp);
        reference = assembler_.assembleMerged(q.scan, other_choice_, config_.merge_window, tf_,
                                              cloud_, &no_return_);
        odometry = tf_.lookup(config_.odom_frame_id, config_.base_frame_id, reference);
      } catch (const TransformError& e) {
        if (newest_transform_ - q.scan.endTime() > config_.max_transform_wait) {
          drop(counters_.scans_dropped_uncovered, e.what());
          continue;
        }
        break;  // wait for newer transforms
      }
      localizer_->visit([&](auto& l) {
        if (pending_initial_) {
          // As drl_localize sets --initial-pose: at the scan's stamp.
          l.setPose(initialPoseAt(*pending_initial_, odometry), q.scan.stamp);
          pending_initial_.reset();
        }
        l.map_updater.setNoReturnBeams(no_return_);
        report_ = l.update(cloud_, odometry, reference);
      });
      last_stamp_ = reference;
      if (report_.accepted()) map_to_odom_ = report_.pose * odometry.inverse(Eigen::Isometry);
      ++counters_.scans_processed;
      ++done;
      const double arrival = q.arrival;
      pop();
      sink(NodeUpdate{report_, odometry, map_to_odom_, reference + config_.transform_tolerance,
                      arrival});
    }
    if (std::isfinite(newest_transform_))
      tf_.forgetBefore(newest_transform_ - config_.transform_history);
    return done;
  }

  std::optional<Pose3> pose() const {
    return localizer_->visit([](const auto& l) { return l.pose(); });
  }
  bool lost() const {
    return localizer_->visit([](const auto& l) { return l.lost(); });
  }
  void clearPose() {
    localizer_->visit([](auto& l) { l.clearPose(); });
  }
  std::size_t queued() const { return queued_; }
  const NodeCounters& counters() const { return counters_; }
  const NodeConfig& config() const { return config_; }
  const TransformBuffer& transforms() const { return tf_; }
  RuntimePlanarLocalizer& localizer() { return *localizer_; }

 private:
  struct Queued {
    LaserScan scan;
    double arrival = 0.0;
  };
  /// The recent scans of another laser: while a primary scan waits for its transforms a fast
  /// laser (a 40 Hz Hokuyo next to an 8 Hz NAV350) delivers several newer ones, and the one
  /// to merge is the newest not newer than the primary.
  struct RecentScans {
    explicit RecentScans(std::size_t kept = 1) : scans(kept) {}
    std::vector<LaserScan> scans;
    std::size_t next = 0, size = 0;
    void push(const LaserScan& s) {
      scans[next] = s;
      next = (next + 1) % scans.size();
      if (size < scans.size()) ++size;
    }
  };

  static ScanAssemblyConfig assemblyConfig(const PlanarPipelineConfig& p, const NodeConfig& n) {
    ScanAssemblyConfig a = p.assembly;
    a.target_frame = n.base_frame_id;
    a.fixed_frame = n.odom_frame_id;
    if (p.map_update.mode == MapUpdateMode::Occupancy)
      a.no_return_range = static_cast<float>(p.map_update.occupancy.no_return_range);
    return a;
  }

  static const char* malformed(const LaserScan& s) {
    if (!std::isfinite(s.stamp)) return "has a non-finite stamp";
    if (!std::isfinite(s.angle_min) || !std::isfinite(s.angle_increment) ||
        !std::isfinite(s.time_increment) || !std::isfinite(s.range_min) ||
        !std::isfinite(s.range_max))
      return "has non-finite angles, times or range limits";
    if (!s.ranges.empty() && s.angle_increment == 0.0f) return "has a zero angle increment";
    if (s.time_increment < 0.0f || s.time_increment * static_cast<float>(s.ranges.size()) > 1.0f)
      return "has beam times outside [0, 1] s";
    if (!s.intensities.empty() && s.intensities.size() != s.ranges.size())
      return "has a different number of intensities and ranges";
    return nullptr;
  }

  /// The pending initial pose moved along the odometry from its stamp to now (`odometry`).
  Pose3 initialPoseAt(const Pose3& pose, const Pose3& odometry) const {
    if (!std::isfinite(pending_initial_stamp_)) return pose;
    try {
      const Pose3 then =
          tf_.lookup(config_.odom_frame_id, config_.base_frame_id, pending_initial_stamp_);
      return pose * then.inverse(Eigen::Isometry) * odometry;
    } catch (const TransformError&) {
      return pose;  // the transforms do not reach back (or forward) to its stamp
    }
  }

  /// For each other laser, its newest kept scan not newer than `stamp` (the replay's rule).
  void chooseOtherScans(double stamp) {
    for (std::size_t j = 0; j < others_.size(); ++j) {
      const LaserScan* best = nullptr;
      for (std::size_t k = 0; k < others_[j].size; ++k) {
        const LaserScan& s = others_[j].scans[k];
        if (s.stamp <= stamp && (!best || s.stamp > best->stamp)) best = &s;
      }
      other_choice_[j] = best;
    }
  }

  void pop() {
    head_ = (head_ + 1) % queue_.size();
    --queued_;
  }
  void drop(std::size_t& counter, const std::string& why) {
    ++counter;
    counters_.last_problem =
        "dropped the scan of " + std::to_string(queue_[head_].scan.stamp) + " s: " + why;
    pop();
  }

  NodeConfig config_;
  PlanarPipelineConfig pipeline_;
  ScanAssembler assembler_;
  std::unique_ptr<RuntimePlanarLocalizer> localizer_;
  TransformBuffer tf_;
  double newest_transform_ = -INFINITY;
  std::vector<Queued> queue_;
  std::size_t head_ = 0, queued_ = 0;
  std::vector<RecentScans> others_;
  std::vector<const LaserScan*> other_choice_;
  PointCloud cloud_;
  std::vector<Eigen::Vector3f> no_return_;
  UpdateReport report_;
  std::optional<Pose3> pending_initial_;
  double pending_initial_stamp_ = std::numeric_limits<double>::quiet_NaN();
  std::optional<Pose3> map_to_odom_;
  std::optional<double> last_stamp_;
  NodeCounters counters_;
};

}  // namespace drl
