#pragma once
// 6 DoF motions of a handheld / flying depth camera over a map, for the depth simulator.
// pose(t) is map -> camera_link (x forward, y left, z up) at t seconds from the start.
//
// Each motion is a smooth closed-form shape f(s) (sums of sinusoids with seeded frequencies
// and phases, so "random-looking" yet reproducible and infinitely differentiable), played at
// s = alpha t. alpha is chosen by sampling the shape: the mean linear speed is the requested
// speed and the peak angular speed stays below the limit (whichever is tighter). The velocity
// is thus smooth, there are no jumps at any frame, and the limits hold at every instant.
//
// The camera keeps `clearance` (0.9 m) above the highest map point: at most 1.5 m + 0.6 m
// from the point it looks at, or farther where the map's objects are taller (ASL arena, 1.56 m
// of objects: 2.4 - 3.6 m from the floor point looked at, 0.9 m or more from any object).
//  * FreeFly: the camera looks at a point that wanders over the central part of the map, from
//    50 - 75 deg above the horizon, its azimuth drifting around the map, with +-8 deg of roll.
//    The map stays in view at all times.
//  * Translation: fixed orientation (looking at the map centre from 65 deg elevation, with a
//    +-1 deg wobble) while the camera translates +-0.5 m horizontally and +-0.2 m vertically.
//  * Rotation: the camera stays (+-2 cm) 0.8 m outside the map's -x edge and turns: yaw swings
//    up to 110 deg from facing the map (+x), so at times it looks past the map (frames with
//    few or no points), pitch between -55 and -15 deg, roll +-10 deg. It starts facing the map.
//    (Turning farther away and back within 10 s would exceed 30 deg/s.)

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>

#include "drl/core/enum_names.hpp"
#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/sim/random.hpp"

namespace drl::sim {

enum class CameraMotion { FreeFly, Translation, Rotation };

inline constexpr EnumName<CameraMotion> kCameraMotionNames[] = {
    {CameraMotion::FreeFly, "free-fly"},
    {CameraMotion::Translation, "translation"},
    {CameraMotion::Rotation, "rotation"}};

inline CameraMotion parseCameraMotion(const std::string& name) {
  if (const auto motion = enumFromName(name, kCameraMotionNames)) return *motion;
  throw Error("camera motion: expected free-fly, translation or rotation, got '" + name + "'");
}

inline const char* cameraMotionName(CameraMotion m) { return enumName(m, kCameraMotionNames, "?"); }

struct CameraTrajectoryOptions {
  CameraMotion motion = CameraMotion::FreeFly;
  double duration = 10.0;                    // s; alpha: fitted over max(duration, 10 s)
  double speed = 0.3;                        // m/s, mean (free-fly, translation)
  double max_angular_speed = radians(30.0);  // rad/s, peak
  std::uint64_t seed = 1;
  /// Height kept above the top of the map (m): nothing comes nearer than the depth camera's
  /// minimum range (0.8 m), so frames have no holes from surfaces too close to measure.
  double clearance = 0.9;
};

/// Camera_link orientation looking along `forward` with the horizon level, then rolled.
inline Eigen::Matrix3d lookRotation(const Eigen::Vector3d& forward, double roll) {
  const Eigen::Vector3d x = forward.normalized();
  Eigen::Vector3d y = Eigen::Vector3d::UnitZ().cross(x);
  if (y.norm() < 1e-9) y = Eigen::Vector3d::UnitY();  // looking straight down or up
  y.normalize();
  const Eigen::Vector3d z = x.cross(y);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return r * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

class CameraTrajectory {
 public:
  /// alpha is fitted over at least this many seconds, so a short run with the same seed is the
  /// beginning of a longer one (a 6-frame test sequence starts like the 300-frame dataset).
  static constexpr double kFitWindow = 10.0;

  /// `map_min` / `map_max`: bounding box of the map; the floor is taken at map_min.z(), except
  /// that objects reaching up are handled by the distances above, not by collision checks.
  CameraTrajectory(const CameraTrajectoryOptions& options, const Eigen::Vector3d& map_min,
                   const Eigen::Vector3d& map_max)
      : options_(options),
        min_(map_min),
        max_(map_max),
        clearance_z_(map_max.z() + options.clearance) {
    if (!(options.duration > 0.0) || !std::isfinite(options.duration)) {
      throw Error("camera trajectory: duration must be > 0");
    }
    if (!(options.speed > 0.0) || !(options.max_angular_speed > 0.0)) {
      throw Error("camera trajectory: speed and angular speed limit must be > 0");
    }
    if (!(map_max.array() >= map_min.array()).all()) {
      throw Error("camera trajectory: empty map bounds");
    }
    std::mt19937_64 rng = makeRng(options.seed, 1000);
    for (auto& w : freq_) w = 0.55 + 0.5 * uniformOpen01(rng);
    for (auto& p : phase_) p = 2.0 * std::numbers::pi * uniformOpen01(rng);
    // Fit alpha: sampled speeds scale linearly with it.
    alpha_ = 1.0;
    for (int iteration = 0; iteration < 6; ++iteration) {
      double mean_speed = 0.0, peak_rate = 0.0;
      measure(std::max(options.duration, kFitWindow), mean_speed, peak_rate);
      double factor = 0.98 * options.max_angular_speed / std::max(peak_rate, 1e-9);
      if (options.motion != CameraMotion::Rotation) {
        factor = std::min(factor, options.speed / std::max(mean_speed, 1e-9));
      }
      alpha_ *= factor;
      if (std::abs(factor - 1.0) < 1e-4) break;
    }
  }

  const CameraTrajectoryOptions& options() const { return options_; }
  double alpha() const { return alpha_; }

  /// map -> camera_link at time t.
  Pose3 pose(double t) const { return shape(alpha_ * t); }

  /// Mean linear speed and peak angular speed over [0, duration] (sampled at 100 Hz).
  void measure(double& mean_speed, double& peak_angular_speed) const {
    measure(options_.duration, mean_speed, peak_angular_speed);
  }
  void measure(double duration, double& mean_speed, double& peak_angular_speed) const {
    const double dt = 0.01;
    const int n = std::max(2, static_cast<int>(std::ceil(duration / dt)));
    double length = 0.0;
    peak_angular_speed = 0.0;
    Pose3 prev = pose(0.0);
    for (int k = 1; k <= n; ++k) {
      const Pose3 cur = pose(k * dt);
      length += (cur.translation() - prev.translation()).norm();
      peak_angular_speed = std::max(peak_angular_speed,
                                    rotationAngle(prev.linear().transpose() * cur.linear()) / dt);
      prev = cur;
    }
    mean_speed = length / (n * dt);
  }

 private:
  double wave(int k, double s) const { return std::sin(freq_[k] * s + phase_[k]); }
  static double smoothMax(double a, double b) {
    return 0.5 * (a + b + std::sqrt((a - b) * (a - b) + 0.01));
  }

  Pose3 shape(double s) const {
    const Eigen::Vector3d c = 0.5 * (min_ + max_);
    const Eigen::Vector3d half = 0.5 * (max_ - min_);
    const double floor_z = min_.z();
    Pose3 p = Pose3::Identity();
    switch (options_.motion) {
      case CameraMotion::FreeFly: {
        const Eigen::Vector3d target(c.x() + 0.3 * half.x() * (wave(0, s) + 0.3 * wave(1, s)),
                                     c.y() + 0.3 * half.y() * (wave(2, s) + 0.3 * wave(3, s)),
                                     floor_z + 0.2);
        const double az = phase_[9] + 0.8 * wave(4, s) + 0.4 * wave(5, s) + 0.25 * s;
        const double el = radians(62.5) + radians(12.5) * wave(6, s);
        // Far enough to clear the top of the map, at least 1.5 m, plus a 0 - 0.6 m swing;
        // the smooth maximum keeps the path infinitely differentiable.
        const double clear = (clearance_z_ - target.z()) / std::sin(el);
        const double dist = smoothMax(1.5, clear) + 0.3 * (1.0 + wave(7, s));
        const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                  std::sin(el));
        p.translation() = target + dist * dir;
        p.linear() = lookRotation(-dir, radians(8.0) * wave(8, s));
        break;
      }
      case CameraMotion::Translation: {
        const double az = phase_[9];
        const double el = radians(65.0);
        const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                  std::sin(el));
        const double dist = smoothMax(2.0, (clearance_z_ + 0.2 - floor_z) / std::sin(el));
        const Eigen::Vector3d base = Eigen::Vector3d(c.x(), c.y(), floor_z) + dist * dir;
        p.translation() =
            base + Eigen::Vector3d(0.5 * wave(0, s), 0.5 * wave(1, s), 0.2 * wave(2, s));
        p.linear() = Eigen::AngleAxisd(radians(1.0) * wave(3, s), Eigen::Vector3d::UnitZ()) *
                     lookRotation(-dir, radians(1.0) * wave(4, s));
        break;
      }
      case CameraMotion::Rotation: {
        // 0.8 m outside the map's -x edge: turning 90 - 100 deg from the map centre leaves
        // only a corner of the map in view, or none of it.
        const Eigen::Vector3d pos(min_.x() - 0.8, c.y(), std::max(floor_z + 1.5, clearance_z_));
        p.translation() = pos + 0.02 * Eigen::Vector3d(wave(0, s), wave(1, s), wave(2, s));
        // Starts facing the map centre (yaw 0 towards +x) and swings away from it.
        const double yaw =
            radians(100.0) * std::sin(s) + radians(10.0) * (wave(3, s) - std::sin(phase_[3]));
        const double pitch = radians(-35.0) + radians(20.0) * wave(4, s);
        const double roll = radians(10.0) * wave(5, s);
        p.linear() = makePose3(0, 0, 0, roll, -pitch, yaw).linear();
        break;
      }
    }
    return p;
  }

  CameraTrajectoryOptions options_;
  Eigen::Vector3d min_, max_;
  std::array<double, 10> freq_{};
  std::array<double, 10> phase_{};
  double clearance_z_ = 0.0;
  double alpha_ = 1.0;
};

}  // namespace drl::sim
