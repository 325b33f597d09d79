#pragma once
// Laser scan -> point cloud in a chosen frame, with per-beam de-skew (paper section 2.1: the
// laser assembler merges measurements using spherical linear interpolation to reduce point
// cloud deformation). Beam i was measured at stamp + i * time_increment while the robot moved;
// it is transformed with the sensor pose at its own time, and the result is expressed in the
// target frame at one reference time, through a fixed frame (usually odom):
//   p_target(t_ref) = T_target<-fixed(t_ref) * T_fixed<-laser(t_i) * p_laser.
// Several scans appended with the same reference time merge several lasers into one cloud.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/laser_scan.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/transform_buffer.hpp"
#include "drl/sensors/scan_assembly_config.hpp"

namespace drl {

class ScanAssembler {
 public:
  explicit ScanAssembler(ScanAssemblyConfig config = {}) : config_(std::move(config)) {}

  const ScanAssemblyConfig& config() const { return config_; }

  /// Reference time used by assemble(): the time of the scan's first beam, as ROS stamps it.
  static double referenceTime(const LaserScan& scan) { return scan.stamp; }

  /// Clears `out` and fills it with the scan's valid beams (in the target frame at the scan's
  /// reference time). Returns the number of points.
  std::size_t assemble(const LaserScan& scan, const TransformBuffer& tf, PointCloud& out) {
    out.clear();
    return append(scan, tf, referenceTime(scan), out);
  }

  /// Appends the scan's valid beams to `out`, in the target frame at `reference_time`, and,
  /// with config().no_return_range > 0 and `no_return_ends`, the far ends of its beams that
  /// returned nothing (de-skewed like the points). Throws drl::TransformError when the
  /// transforms do not cover the scan (no extrapolation).
  std::size_t append(const LaserScan& scan, const TransformBuffer& tf, double reference_time,
                     PointCloud& out, std::vector<Eigen::Vector3f>* no_return_ends = nullptr);

  /// One update's cloud from several lasers, as drl_localize and the node build it: clears
  /// `out` (and `no_return_ends`), appends `primary` at its reference time, then each scan of
  /// `others` (null entries skipped) that is not newer than that time and less than
  /// `merge_window` seconds older, de-skewed to the same time. Returns the reference time.
  /// Throws drl::TransformError as append() does.
  double assembleMerged(const LaserScan& primary, std::span<const LaserScan* const> others,
                        double merge_window, const TransformBuffer& tf, PointCloud& out,
                        std::vector<Eigen::Vector3f>* no_return_ends = nullptr) {
    const double reference = referenceTime(primary);
    out.clear();
    if (no_return_ends) no_return_ends->clear();
    append(primary, tf, reference, out, no_return_ends);
    for (const LaserScan* other : others) {
      if (other && other->stamp <= reference && reference - other->stamp < merge_window)
        append(*other, tf, reference, out, no_return_ends);
    }
    return reference;
  }

 private:
  struct BeamTable {
    float angle_min = 0, angle_increment = 0;
    std::size_t count = 0;
    std::vector<float> cos, sin;
  };
  const BeamTable& beamTable(const LaserScan& scan);
  bool keepRange(const LaserScan& scan, float r) const {
    if (!std::isfinite(r)) return false;
    if (r <= scan.range_min + config_.range_min_margin) return false;
    if (r >= scan.range_max - config_.range_max_margin) return false;
    return r >= config_.min_range && r <= config_.max_range;
  }
  // A beam that saw nothing within the laser's range (REP 117: +inf; drivers that report
  // range_max instead). Not NaN (an error) and not -inf (too close).
  bool noReturn(const LaserScan& scan, float r) const {
    if (r == std::numeric_limits<float>::infinity()) return true;
    return std::isfinite(r) && scan.range_max > 0.0f &&
           r >= scan.range_max - config_.range_max_margin;
  }

  ScanAssemblyConfig config_;
  std::unordered_map<std::string, BeamTable> tables_;  // per laser frame, reused every scan
  std::vector<double> knot_times_;
  std::vector<Eigen::Quaterniond> knot_rotations_;
  std::vector<Eigen::Vector3d> knot_translations_;
};

// ---------------------------------------------------------------------------------------------

inline const ScanAssembler::BeamTable& ScanAssembler::beamTable(const LaserScan& scan) {
  BeamTable& t = tables_[scan.frame_id];
  if (t.count != scan.ranges.size() || t.angle_min != scan.angle_min ||
      t.angle_increment != scan.angle_increment) {
    t.count = scan.ranges.size();
    t.angle_min = scan.angle_min;
    t.angle_increment = scan.angle_increment;
    t.cos.resize(t.count);
    t.sin.resize(t.count);
    for (std::size_t i = 0; i < t.count; ++i) {
      const double a = static_cast<double>(scan.angle_min) +
                       static_cast<double>(i) * static_cast<double>(scan.angle_increment);
      t.cos[i] = static_cast<float>(std::cos(a));
      t.sin[i] = static_cast<float>(std::sin(a));
    }
  }
  return t;
}

inline std::size_t ScanAssembler::append(const LaserScan& scan, const TransformBuffer& tf,
                                         double reference_time, PointCloud& out,
                                         std::vector<Eigen::Vector3f>* no_return_ends) {
  if (!std::isfinite(scan.stamp) || !std::isfinite(reference_time)) {
    throw Error("scan assembler: non-finite scan stamp or reference time");
  }
  if (!std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment) ||
      !std::isfinite(scan.time_increment) || scan.time_increment < 0.0f) {
    throw Error("scan assembler: scan in frame '" + scan.frame_id +
                "' has invalid angle/time fields");
  }
  if (!scan.intensities.empty() && scan.intensities.size() != scan.ranges.size()) {
    throw Error("scan assembler: scan in frame '" + scan.frame_id + "' has " +
                std::to_string(scan.intensities.size()) + " intensities for " +
                std::to_string(scan.ranges.size()) + " ranges");
  }
  const std::size_t n = scan.ranges.size();
  if (n == 0) return 0;
  const BeamTable& table = beamTable(scan);

  const FrameId target = tf.frameId(config_.target_frame);
  const FrameId fixed = tf.frameId(config_.fixed_frame);
  const FrameId laser = tf.frameId(scan.frame_id);
  const Pose3 target_from_fixed = tf.lookup(target, fixed, reference_time);
  const bool keep_intensity = config_.keep_intensities && !scan.intensities.empty();

  // Indices of the first and last valid beams bound the span that needs transforms, so a scan
  // whose invalid tail lies outside the odometry range still assembles.
  std::size_t first = n, last = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (keepRange(scan, scan.ranges[i])) {
      if (first == n) first = i;
      last = i;
    }
  }
  if (first == n) return 0;

  const std::size_t before = out.points.size();
  const bool ends = no_return_ends != nullptr && config_.no_return_range > 0.0f;
  // What beam i gives: a point, a no-return end, or nothing (then no transform is needed).
  auto wanted = [&](std::size_t i) {
    return keepRange(scan, scan.ranges[i]) || (ends && noReturn(scan, scan.ranges[i]));
  };
  auto emit = [&](std::size_t i, const Eigen::Matrix3f& r, const Eigen::Vector3f& t) {
    const float range = scan.ranges[i];
    if (!keepRange(scan, range)) {  // a no-return beam (wanted)
      const float far = config_.no_return_range;
      no_return_ends->push_back(r * Eigen::Vector3f(far * table.cos[i], far * table.sin[i], 0.0f) +
                                t);
      return;
    }
    const Eigen::Vector3f p(range * table.cos[i], range * table.sin[i], 0.0f);
    out.points.push_back(r * p + t);
    if (keep_intensity) out.intensities.push_back(scan.intensities[i]);
  };

  const bool moving = config_.deskew && scan.time_increment > 0.0f;
  if (!moving) {
    const double t = config_.deskew ? scan.stamp : reference_time;
    const Pose3 m = target_from_fixed * tf.lookup(fixed, laser, t);
    const Eigen::Matrix3f r = m.linear().cast<float>();
    const Eigen::Vector3f tr = m.translation().cast<float>();
    for (std::size_t i = first; i <= last; ++i) {
      if (wanted(i)) emit(i, r, tr);
    }
  } else if (config_.deskew_knot_interval <= 0.0) {
    for (std::size_t i = first; i <= last; ++i) {
      if (!wanted(i)) continue;
      const Pose3 m = target_from_fixed * tf.lookup(fixed, laser, scan.beamTime(i));
      emit(i, m.linear().cast<float>(), m.translation().cast<float>());
    }
  } else {
    // Exact sensor poses at evenly spaced knots over [t_first, t_last]; beams interpolate.
    const double t0 = scan.beamTime(first);
    const double t1 = scan.beamTime(last);
    const auto knots =
        static_cast<std::size_t>(std::ceil((t1 - t0) / config_.deskew_knot_interval)) + 1;
    knot_times_.resize(knots);
    knot_rotations_.resize(knots);
    knot_translations_.resize(knots);
    for (std::size_t k = 0; k < knots; ++k) {
      const double t =
          knots == 1 ? t0
                     : t0 + (t1 - t0) * static_cast<double>(k) / static_cast<double>(knots - 1);
      const Pose3 m = target_from_fixed * tf.lookup(fixed, laser, t);
      knot_times_[k] = t;
      knot_rotations_[k] = Eigen::Quaterniond(m.linear());
      if (k > 0 && knot_rotations_[k].dot(knot_rotations_[k - 1]) < 0.0) {
        knot_rotations_[k].coeffs() *= -1.0;  // same hemisphere, so lerp takes the short way
      }
      knot_translations_[k] = m.translation();
    }
    std::size_t k = 0;
    for (std::size_t i = first; i <= last; ++i) {
      if (!wanted(i)) continue;
      const double t = scan.beamTime(i);
      while (k + 2 < knots && t > knot_times_[k + 1]) ++k;
      const double span = knots == 1 ? 1.0 : knot_times_[k + 1] - knot_times_[k];
      const double alpha = knots == 1 ? 0.0 : std::clamp((t - knot_times_[k]) / span, 0.0, 1.0);
      const std::size_t k1 = knots == 1 ? k : k + 1;
      Eigen::Quaterniond q;
      q.coeffs() =
          (1.0 - alpha) * knot_rotations_[k].coeffs() + alpha * knot_rotations_[k1].coeffs();
      q.normalize();
      const Eigen::Vector3d tr =
          (1.0 - alpha) * knot_translations_[k] + alpha * knot_translations_[k1];
      emit(i, q.toRotationMatrix().cast<float>(), tr.cast<float>());
    }
  }
  return out.points.size() - before;
}

}  // namespace drl
