#pragma once
// Tilting 2D laser -> 3D cloud (paper section 2.1: the laser assembler merges successive
// measurements with spherical linear interpolation to reduce cloud deformation). Successive
// tilted scans are accumulated into one cloud in the target frame (the robot base) at one
// reference time. Every beam goes through ScanAssembler, i.e. through the transform buffer
// at its own time, so both the tilt motion and the robot motion during the sweep are undone:
//   p_target(t_ref) = T_target<-fixed(t_ref) * T_fixed<-laser(t_beam) * p_laser.
// Beams are first accumulated in the fixed frame (odom), which does not depend on the
// reference time; the reference time is only known when the sweep ends, and the whole cloud
// is then moved once into the target frame.
//
// A sweep ends when the tilt direction reverses (a half sweep, one tilt stroke), after two
// reversals (a full up-and-down period), or after a time window. The tilt angle is read from
// the transform buffer (tilt_parent <- tilt_child, rotation about tilt_axis) at the first and
// last beam of each scan, so the sweep boundaries follow the real tilt motion and need no
// knowledge of the tilt period. Buffers are reused: once the largest sweep has been seen,
// adding scans does not allocate.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/laser_scan.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/transform_buffer.hpp"
#include "drl/sensors/scan_assembler.hpp"

namespace drl {

enum class SweepMode {
  HalfSweep,   // ends at each tilt reversal (one stroke, bottom -> top or top -> bottom)
  FullSweep,   // ends at every second tilt reversal (one up-and-down period)
  TimeWindow,  // ends when the scans span `window` seconds (needs no tilt frames)
};

enum class SweepReference {
  LastScan,    // stamp of the sweep's last scan: the freshest pose, what tracking reports
  MiddleScan,  // stamp of the scan in the middle of the sweep
};

struct SweepAssemblyConfig {
  /// Target and fixed frames, range cut-offs and per-beam de-skew of each scan.
  ScanAssemblyConfig scan;
  SweepMode mode = SweepMode::HalfSweep;
  SweepReference reference = SweepReference::LastScan;
  /// Tilt joint: the rotation of tilt_child in tilt_parent about tilt_axis is the tilt angle.
  std::string tilt_parent = "laser_tilt_mount_link";
  std::string tilt_child = "laser_tilt_link";
  Eigen::Vector3d tilt_axis = Eigen::Vector3d::UnitY();
  /// A scan whose tilt changes by less than this (rad) between its first and last beam has
  /// no direction (the mount rests at an end stop or is parked) and cannot start or end a
  /// stroke.
  double min_scan_tilt_change = radians(0.1);
  /// TimeWindow: sweep length (s). Half / full sweeps also end after this long when > 0, so
  /// a stalled tilt mount does not grow one cloud forever.
  double window = 0.0;
  /// Move the scans through the fixed frame with the robot motion (odometry). Without it each
  /// scan is placed with the target <- laser transform at its own time, as if the robot stood
  /// still during the sweep (what a naive assembler does; for comparison).
  bool compensate_motion = true;
};

class SweepAssembler {
 public:
  explicit SweepAssembler(SweepAssemblyConfig config = {}) : config_(std::move(config)) {
    if (config_.mode == SweepMode::TimeWindow && !(config_.window > 0.0)) {
      throw Error("sweep assembler: the time-window mode needs a positive window");
    }
    if (!(config_.window >= 0.0) || !std::isfinite(config_.window)) {
      throw Error("sweep assembler: the window must be finite and non-negative");
    }
    if (config_.mode != SweepMode::TimeWindow) {
      if (config_.tilt_parent.empty() || config_.tilt_child.empty()) {
        throw Error("sweep assembler: half / full sweeps need the tilt joint's frames");
      }
      if (!(config_.tilt_axis.norm() > 0.0) || !config_.tilt_axis.allFinite()) {
        throw Error("sweep assembler: the tilt axis must be a finite non-zero vector");
      }
      config_.tilt_axis.normalize();
    }
    // Scans are assembled into the fixed frame (target = fixed, so the reference time does not
    // matter). Without motion compensation the fixed frame is the target itself: each scan is
    // placed with the target <- laser transform at its own beam times (the tilt only).
    ScanAssemblyConfig sc = config_.scan;
    if (!config_.compensate_motion) sc.fixed_frame = sc.target_frame;
    sc.target_frame = sc.fixed_frame;
    scan_assembler_ = ScanAssembler(sc);
  }

  const SweepAssemblyConfig& config() const { return config_; }

  /// Adds one scan (scans must come in time order). Returns true when a sweep has just been
  /// completed; it is then in cloud(), at referenceTime(). Per the mode, the completing scan
  /// either belongs to the finished sweep (time window) or, when its tilt direction reverses,
  /// starts the next one. Throws drl::TransformError when the transforms do not cover the
  /// scan; the sweep being accumulated is then left as it was.
  bool add(const LaserScan& scan, const TransformBuffer& tf);

  /// Ends the sweep being accumulated now (e.g. at the end of a recording). Returns false when
  /// it holds no scan.
  bool flush(const TransformBuffer& tf);

  /// Drops the sweep being accumulated (the last completed cloud stays available).
  void reset() {
    fixed_points_.clear();
    scan_stamps_.clear();
    direction_ = 0;
    reversals_ = 0;
  }

  /// The last completed sweep, in the target frame at referenceTime().
  const PointCloud& cloud() const { return cloud_; }
  double referenceTime() const { return reference_time_; }
  /// Scans and time span (first scan stamp to last beam) of the last completed sweep.
  std::size_t scans() const { return cloud_scans_; }
  double startTime() const { return cloud_start_; }
  double endTime() const { return cloud_end_; }
  /// Tilt range (rad) covered by the last completed sweep.
  double minTilt() const { return cloud_tilt_min_; }
  double maxTilt() const { return cloud_tilt_max_; }
  /// Scans accumulated in the sweep not yet completed.
  std::size_t pendingScans() const { return scan_stamps_.size(); }

  /// Signed tilt angle (rad) at `time`: rotation of tilt_child in tilt_parent about tilt_axis.
  double tiltAngle(const TransformBuffer& tf, double time) const {
    const Eigen::Quaterniond q(
        tf.lookup(tf.frameId(config_.tilt_parent), tf.frameId(config_.tilt_child), time).linear());
    // Swing-twist decomposition: the twist about the axis is 2 atan2(q.vec . axis, q.w).
    return 2.0 * std::atan2(q.vec().dot(config_.tilt_axis), q.w());
  }

 private:
  bool complete(const TransformBuffer& tf);

  SweepAssemblyConfig config_;
  ScanAssembler scan_assembler_;
  PointCloud scan_points_;           // the scan being added, in the fixed frame
  PointCloud fixed_points_;          // the sweep being accumulated, in the fixed frame
  std::vector<double> scan_stamps_;  // its scans' stamps
  double pending_start_ = 0.0, pending_end_ = 0.0;
  double pending_tilt_min_ = 0.0, pending_tilt_max_ = 0.0;
  int direction_ = 0;  // tilt direction of the pending sweep: -1, +1, 0 = not known yet
  int reversals_ = 0;  // reversals inside the pending sweep (full-sweep mode)

  PointCloud cloud_;
  double reference_time_ = 0.0, cloud_start_ = 0.0, cloud_end_ = 0.0;
  double cloud_tilt_min_ = 0.0, cloud_tilt_max_ = 0.0;
  std::size_t cloud_scans_ = 0;
};

// ---------------------------------------------------------------------------------------------

inline bool SweepAssembler::complete(const TransformBuffer& tf) {
  if (scan_stamps_.empty()) return false;
  const std::size_t n = scan_stamps_.size();
  const double t_ref =
      config_.reference == SweepReference::LastScan ? scan_stamps_[n - 1] : scan_stamps_[n / 2];
  // One lookup for the whole sweep: fixed frame -> target frame at the reference time.
  const Pose3 target_from_fixed =
      tf.lookup(tf.frameId(config_.scan.target_frame),
                tf.frameId(scan_assembler_.config().fixed_frame), t_ref);
  const Eigen::Matrix3f r = target_from_fixed.linear().cast<float>();
  const Eigen::Vector3f t = target_from_fixed.translation().cast<float>();
  cloud_.points.resize(fixed_points_.points.size());
  for (std::size_t i = 0; i < fixed_points_.points.size(); ++i)
    cloud_.points[i] = r * fixed_points_.points[i] + t;
  cloud_.intensities.assign(fixed_points_.intensities.begin(), fixed_points_.intensities.end());
  cloud_.normals.clear();
  reference_time_ = t_ref;
  cloud_scans_ = n;
  cloud_start_ = pending_start_;
  cloud_end_ = pending_end_;
  cloud_tilt_min_ = pending_tilt_min_;
  cloud_tilt_max_ = pending_tilt_max_;
  reset();
  return true;
}

inline bool SweepAssembler::flush(const TransformBuffer& tf) { return complete(tf); }

inline bool SweepAssembler::add(const LaserScan& scan, const TransformBuffer& tf) {
  if (!std::isfinite(scan.stamp)) throw Error("sweep assembler: non-finite scan stamp");
  if (!scan_stamps_.empty() && scan.stamp < scan_stamps_.back()) {
    throw Error("sweep assembler: scans must be added in time order");
  }
  const double t_end = scan.ranges.empty() ? scan.stamp : scan.beamTime(scan.ranges.size() - 1);

  // Tilt direction of this scan (half / full sweeps).
  int dir = 0;
  double tilt0 = 0.0, tilt1 = 0.0;
  if (config_.mode != SweepMode::TimeWindow) {
    tilt0 = tiltAngle(tf, scan.stamp);
    tilt1 = tiltAngle(tf, t_end);
    const double change = tilt1 - tilt0;
    if (std::abs(change) >= config_.min_scan_tilt_change) dir = change > 0.0 ? 1 : -1;
  }

  // Assemble the scan first (the only step that can fail on missing transforms), so a failure
  // leaves every state as it was.
  scan_points_.clear();
  scan_assembler_.append(scan, tf, scan.stamp, scan_points_);

  // A reversal ends the pending sweep before this scan (this scan starts the next stroke).
  bool completed = false;
  if (dir != 0 && direction_ != 0 && dir != direction_) {
    if (config_.mode == SweepMode::HalfSweep || reversals_ == 1) {
      completed = complete(tf);
    } else {
      ++reversals_;
    }
  }
  if (!scan_stamps_.empty() && config_.window > 0.0 && t_end - pending_start_ > config_.window &&
      config_.mode != SweepMode::TimeWindow) {
    completed = complete(tf) || completed;  // stalled tilt: do not grow one cloud forever
  }

  fixed_points_.points.insert(fixed_points_.points.end(), scan_points_.points.begin(),
                              scan_points_.points.end());
  fixed_points_.intensities.insert(fixed_points_.intensities.end(),
                                   scan_points_.intensities.begin(),
                                   scan_points_.intensities.end());
  if (scan_stamps_.empty()) {
    pending_start_ = scan.stamp;
    pending_tilt_min_ = std::min(tilt0, tilt1);
    pending_tilt_max_ = std::max(tilt0, tilt1);
  }
  scan_stamps_.push_back(scan.stamp);
  pending_end_ = t_end;
  pending_tilt_min_ = std::min({pending_tilt_min_, tilt0, tilt1});
  pending_tilt_max_ = std::max({pending_tilt_max_, tilt0, tilt1});
  if (dir != 0) direction_ = dir;

  if (config_.mode == SweepMode::TimeWindow && t_end - pending_start_ >= config_.window) {
    completed = complete(tf) || completed;
  }
  return completed;
}

}  // namespace drl
