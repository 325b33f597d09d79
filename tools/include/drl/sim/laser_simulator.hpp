#pragma once
// Simulated 2D laser scanner. A real scanner sweeps its beams one after the other while the
// robot moves, so beam i is cast from the sensor pose at its own time stamp + i *
// time_increment, never from one pose for the whole scan: a simulated scan is then skewed
// exactly like a real one, which is what de-skewing has to undo (and what its tests check).
//
// Ranges follow REP 117: the noisy measurement is the exact ray-cast distance plus zero-mean
// Gaussian noise; +inf when nothing is hit within range_max (or the noisy value exceeds it),
// -inf when the measurement falls below range_min. Intensities are left empty: the simulator
// has no reflectivity model and an empty vector is what drivers without intensities publish.

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <utility>

#include "drl/core/error.hpp"
#include "drl/core/laser_scan.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/core/pose.hpp"
#include "drl/sim/random.hpp"
#include "drl/sim/ray_caster.hpp"

namespace drl::sim {

struct LaserModel {
  double angle_min = 0.0;                   // rad, first beam in the sensor frame
  double angle_increment = radians(0.25);   // rad between beams (counter-clockwise)
  int beam_count = 1440;                    //
  double time_increment = 86.9e-6;          // s between beams
  double scan_period = 0.125;               // s between scan starts
  double range_min = 0.5;                   // m
  double range_max = 250.0;                 // m
  double range_noise_sigma = 0.01;          // m, standard deviation of the range noise
  Pose2 mount = makePose2(0.25, 0.0, 0.0);  // sensor pose on the robot base

  double angleMax() const { return angle_min + (beam_count - 1) * angle_increment; }
  /// Time from the first to the last beam of one scan.
  double sweepDuration() const { return (beam_count - 1) * time_increment; }

  /// SICK NAV350-like: 360 deg, 0.25 deg, 8 Hz, ranges 0.5 - 250 m, mounted at the front.
  static LaserModel nav350() { return LaserModel{}; }

  /// Hokuyo UTM-30LX-like rear scanner: 270 deg, 0.25 deg (1081 beams), 40 Hz, 0.1 - 30 m,
  /// mounted at the back looking backwards (the second laser of a two-scanner robot).
  static LaserModel hokuyoRear() {
    LaserModel m;
    m.angle_min = radians(-135.0);
    m.angle_increment = radians(0.25);
    m.beam_count = 1081;
    m.scan_period = 0.025;
    m.time_increment = 0.025 / 1440.0;  // the mirror turns a full circle per scan
    m.range_min = 0.1;
    m.range_max = 30.0;
    m.range_noise_sigma = 0.01;
    m.mount = makePose2(-0.25, 0.0, std::numbers::pi);
    return m;
  }

  /// Throws drl::Error naming the bad field.
  void validate() const {
    auto bad = [](const std::string& what) { throw Error("LaserModel: " + what); };
    if (beam_count < 1) bad("beam_count must be >= 1");
    if (!std::isfinite(angle_min) || !std::isfinite(angle_increment)) bad("angles must be finite");
    if (!(time_increment >= 0.0) || !std::isfinite(time_increment))
      bad("time_increment must be >= 0");
    if (!(scan_period > 0.0) || !std::isfinite(scan_period)) bad("scan_period must be > 0");
    if (!(range_min >= 0.0) || !(range_max > range_min) || !std::isfinite(range_max)) {
      bad("need 0 <= range_min < range_max (finite)");
    }
    if (!(range_noise_sigma >= 0.0) || !std::isfinite(range_noise_sigma)) {
      bad("range_noise_sigma must be >= 0");
    }
    if (!isFinite(mount)) bad("mount pose must be finite");
  }
};

/// Fills a LaserScan's header fields (everything but frame_id and the ranges) from the model.
inline LaserScan emptyScan(const LaserModel& model, double stamp) {
  LaserScan scan;
  scan.stamp = stamp;
  scan.receive_time = stamp + model.sweepDuration();  // a scan is published once complete
  scan.angle_min = static_cast<float>(model.angle_min);
  scan.angle_max = static_cast<float>(model.angleMax());
  scan.angle_increment = static_cast<float>(model.angle_increment);
  scan.time_increment = static_cast<float>(model.time_increment);
  scan.scan_time = static_cast<float>(model.scan_period);
  scan.range_min = static_cast<float>(model.range_min);
  scan.range_max = static_cast<float>(model.range_max);
  return scan;
}

/// Simulates one scan starting at `stamp`. `base_pose_at(t)` returns the map-frame Pose2 of the
/// robot base at time t; it is called once per beam, at that beam's time. One normal sample is
/// drawn per beam whatever the outcome, so the noise stream does not depend on the map.
template <class BasePoseAt>
LaserScan simulateScan(const RayCaster& caster, BasePoseAt&& base_pose_at, double stamp,
                       const LaserModel& model, std::mt19937_64& rng) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  LaserScan scan = emptyScan(model, stamp);
  scan.ranges.resize(static_cast<std::size_t>(model.beam_count));
  const double mount_yaw = yawOf(model.mount);
  // Cast at exactly the times and angles a consumer computes from the (float) LaserScan fields,
  // so de-skewing a simulated scan can be checked to the last digit.
  const double dt = scan.time_increment;
  const double a0 = scan.angle_min;
  const double da = scan.angle_increment;
  for (int i = 0; i < model.beam_count; ++i) {
    const double t = stamp + i * dt;
    const Pose2 base = base_pose_at(t);
    const Pose2 sensor = base * model.mount;
    const double angle = yawOf(base) + mount_yaw + a0 + i * da;
    const double truth = caster.cast(sensor.translation(), angle, model.range_max);
    const double noise = model.range_noise_sigma * standardNormal(rng);
    double r = truth + noise;
    if (!std::isfinite(truth) || r > model.range_max) {
      r = kInf;
    } else if (r < model.range_min) {
      r = -kInf;
    }
    scan.ranges[static_cast<std::size_t>(i)] = static_cast<float>(r);
  }
  return scan;
}

template <class BasePoseAt>
LaserScan simulateScan(const OccupancyGrid& grid, BasePoseAt&& base_pose_at, double stamp,
                       const LaserModel& model, std::mt19937_64& rng) {
  return simulateScan(RayCaster(grid), std::forward<BasePoseAt>(base_pose_at), stamp, model, rng);
}

}  // namespace drl::sim
