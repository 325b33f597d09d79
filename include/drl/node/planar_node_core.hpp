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
//     accepted pose, stamped transform_tolerance after the scan (AMCL and DRL post-date it);
//   - with a map update (map_update.mode), the updated map as a map_server grid at most every
//     map_publish_period.
// The transforms, the initial pose, map -> odom and the updated map's timing are NodeCoreBase
// (drl/node/node_core_base.hpp), shared with the 6 DoF core (drl/node/spatial_node_core.hpp).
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
#include "drl/node/input_queue.hpp"
#include "drl/node/node_config.hpp"
#include "drl/node/node_core_base.hpp"
#include "drl/node/node_update.hpp"
#include "drl/pipeline/configured_planar_localizer.hpp"
#include "drl/pipeline/planar_pipeline_config.hpp"
#include "drl/pipeline/update_report.hpp"
#include "drl/sensors/scan_assembler.hpp"

namespace drl {

class PlanarNodeCore : public NodeCoreBase {
 public:
  /// `lasers`: how many scan streams feed the node; stream 0 paces the updates, the others
  /// are merged into its scans (drl_localize's repeated --scan-topic).
  PlanarNodeCore(const OccupancyGrid& map, const PlanarPipelineConfig& pipeline,
                 const NodeConfig& node, std::size_t lasers = 1)
      : NodeCoreBase(node),
        pipeline_(pipeline),
        assembler_(assemblyConfig(pipeline, node)),
        localizer_(std::make_unique<RuntimePlanarLocalizer>(map, pipeline, &map_cache_)),
        queue_(node.max_queued_scans),
        others_(lasers > 0 ? lasers - 1 : 0, RecentScans(node.kept_other_scans)),
        other_choice_(others_.size(), nullptr) {
    if (lasers == 0) throw Error("node: at least one laser");
  }

  /// A new map (e.g. a latched /map message): the pipeline is rebuilt for it, the pose kept.
  void setMap(const OccupancyGrid& map) {
    const std::optional<Pose3> pose = this->pose();
    auto next = std::make_unique<RuntimePlanarLocalizer>(map, pipeline_, &map_cache_);
    localizer_ = std::move(next);
    if (pose && last_stamp_) localizer_->visit([&](auto& l) { l.setPose(*pose, *last_stamp_); });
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
    if (queue_.full()) drop(counters_.scans_dropped_queue_full, "the scan queue is full");
    Queued& slot = queue_.push();
    slot.scan = scan;
    slot.arrival = arrival;
  }

  /// Processes every queued scan the transforms cover, oldest first; sink(const NodeUpdate&)
  /// is called for each. Returns how many were processed.
  template <class Sink>
  std::size_t process(Sink&& sink) {
    std::size_t done = 0;
    if (const std::optional<double> old_after = tf_.takeClockReset())
      while (!queue_.empty() && queue_.front().scan.stamp > *old_after) {
        ++counters_.inputs_dropped_clock_reset;
        queue_.pop();
      }
    while (!queue_.empty()) {
      Queued& q = queue_.front();
      Pose3 odometry;
      double reference = 0.0;
      try {
        chooseOtherScans(q.scan.stamp);
        reference = assembler_.assembleMerged(q.scan, other_choice_, config_.merge_window,
                                              tf_.buffer(), cloud_, &no_return_);
        odometry = tf_.odometry(reference);
      } catch (const TransformError& e) {
        if (tf_.gaveUpOn(q.scan.endTime())) {
          drop(counters_.scans_dropped_uncovered, e.what());
          continue;
        }
        break;  // wait for newer transforms
      }
      const std::optional<Pose3> initial = takeInitialPose(odometry);
      localizer_->visit([&](auto& l) {
        // As drl_localize sets --initial-pose: at the scan's stamp.
        if (initial) l.setPose(*initial, q.scan.stamp);
        l.map_updater.setNoReturnBeams(no_return_);
        report_ = l.update(cloud_, odometry, reference);
      });
      last_stamp_ = reference;
      ++done;
      const double arrival = q.arrival;
      queue_.pop();
      NodeUpdate u = finished(report_, odometry, reference, arrival);
      if (mapDue(reference)) {
        published_grid_ =
            localizer_->visit([](const auto& l) { return l.map_updater.currentGrid(l.map()); });
        u.updated_grid = &published_grid_;
      }
      sink(u);
    }
    tf_.forgetOld();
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
  std::size_t queued() const { return queue_.size(); }
  RuntimePlanarLocalizer& localizer() { return *localizer_; }
  /// What preparing the current map did with its cache (pipeline.map.cache).
  const MapCacheReport& mapCache() const { return map_cache_; }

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

  void drop(std::size_t& counter, const std::string& why) {
    countDrop(counter, "scan", queue_.front().scan.stamp, why);
    queue_.pop();
  }

  PlanarPipelineConfig pipeline_;
  ScanAssembler assembler_;
  MapCacheReport map_cache_;
  std::unique_ptr<RuntimePlanarLocalizer> localizer_;
  InputQueue<Queued> queue_;
  std::vector<RecentScans> others_;
  std::vector<const LaserScan*> other_choice_;
  PointCloud cloud_;
  std::vector<Eigen::Vector3f> no_return_;
  UpdateReport report_;
  std::optional<double> last_stamp_;
  OccupancyGrid published_grid_;
};

}  // namespace drl
