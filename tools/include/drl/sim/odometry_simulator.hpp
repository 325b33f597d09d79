#pragma once
// Simulated wheel odometry. The odom frame coincides with the robot's true pose at the first
// sample (odometry starts at identity), and every later sample composes the true motion since
// the previous sample, corrupted the way wheel odometry is:
//   v' = v (1 + linear_bias + linear_sigma n1)                         (wheel radius error)
//   w' = w (1 + angular_bias + angular_sigma n2) + curvature_bias |v|   (wheel base error,
//                                                                        unequal wheel radii)
// with n1, n2 standard normal, drawn afresh per sample (so the random part is per-sample white
// noise whose effect shrinks with the rate; the biases are what makes odometry drift).
//
// The increment is not integrated from the velocities: the exact relative motion between the
// two true poses is scaled instead (translation by v'/v, rotation by w'/w plus the curvature
// drift). Numerical integration would add an error that is not part of the noise model; this
// way zero noise gives exactly the true relative motion, and a static robot has static
// odometry however noisy it is.

#include <cmath>
#include <random>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/sim/random.hpp"
#include "drl/sim/trajectory_generator.hpp"

namespace drl::sim {

struct OdometryNoise {
  double linear_sigma = 0.0;    // relative standard deviation of v, per sample
  double angular_sigma = 0.0;   // relative standard deviation of w, per sample
  double linear_bias = 0.0;     // relative scale error of v
  double angular_bias = 0.0;    // relative scale error of w
  double curvature_bias = 0.0;  // rad of yaw drift per metre driven

  /// The model behind drl_simulate --odom-noise L: sigma L on both velocities, scale biases
  /// +L/2 on v and -L/2 on w, curvature drift L/20 rad/m (L = 0.02: 1 % distance error,
  /// -1 % rotation error, 0.001 rad/m).
  static OdometryNoise fromLevel(double level) {
    if (!(level >= 0.0) || !std::isfinite(level)) throw Error("odometry noise level must be >= 0");
    OdometryNoise n;
    n.linear_sigma = level;
    n.angular_sigma = level;
    n.linear_bias = 0.5 * level;
    n.angular_bias = -0.5 * level;
    n.curvature_bias = level / 20.0;
    return n;
  }
};

struct OdometryReading {
  double stamp = 0.0;
  Pose2 pose = Pose2::Identity();  // odom <- base
  double linear_velocity = 0.0;    // noisy, as the driver reports it
  double angular_velocity = 0.0;
};

class OdometrySimulator {
 public:
  OdometrySimulator(const OdometryNoise& noise, std::mt19937_64 rng) : noise_(noise), rng_(rng) {}

  /// Next odometry sample from the true state at `stamp` (stamps must increase). The first
  /// call defines the odom frame and returns the identity pose.
  OdometryReading update(double stamp, const MotionState& truth) {
    const double n1 = standardNormal(rng_);
    const double n2 = standardNormal(rng_);
    const double fv = 1.0 + noise_.linear_bias + noise_.linear_sigma * n1;
    const double fw = 1.0 + noise_.angular_bias + noise_.angular_sigma * n2;
    OdometryReading r;
    r.stamp = stamp;
    r.linear_velocity = truth.linear_velocity * fv;
    r.angular_velocity =
        truth.angular_velocity * fw + noise_.curvature_bias * std::abs(truth.linear_velocity);
    if (!started_) {
      started_ = true;
      odom_ = Pose2::Identity();
    } else {
      if (!(stamp > last_stamp_)) throw Error("odometry simulator: stamps must increase");
      const Pose2 delta = last_truth_.inverse(Eigen::Isometry) * truth.pose;
      const Eigen::Vector2d dt = delta.translation();
      const double dtheta = yawOf(delta);
      const Eigen::Vector2d noisy_t = dt * fv;
      const double noisy_theta = dtheta * fw + noise_.curvature_bias * dt.norm();
      odom_ = odom_ * makePose2(noisy_t.x(), noisy_t.y(), noisy_theta);
      // Rebuild from (x, y, yaw) so thousands of compositions keep an exact rotation matrix.
      odom_ = makePose2(odom_.translation().x(), odom_.translation().y(), yawOf(odom_));
    }
    last_truth_ = truth.pose;
    last_stamp_ = stamp;
    r.pose = odom_;
    return r;
  }

 private:
  OdometryNoise noise_;
  std::mt19937_64 rng_;
  bool started_ = false;
  double last_stamp_ = 0.0;
  Pose2 last_truth_ = Pose2::Identity();
  Pose2 odom_ = Pose2::Identity();
};

}  // namespace drl::sim
