#pragma once
// Builds a complete simulated drl::Dataset from a map and a ground-truth motion: what
// tools/drl_simulate writes and what tests use instead of a recording.
//
// Contents (frame and topic names configurable, defaults shown):
//  * /tf: odom -> base_footprint at the odometry rate (noisy wheel odometry, identity at the
//    first sample), and one static base_footprint -> <laser frame> per laser;
//  * /odom: the same odometry as OdometrySample (pose, twist = noisy v and w; covariances are
//    not modelled and left zero);
//  * one scan topic per laser, every beam cast at its own time (see laser_simulator.hpp);
//  * ground truth: the exact map -> base_footprint pose at every odometry stamp and every scan
//    stamp, so interpolating it at a beam time is precise (frame "map").
// Stamps start at config.start_time (default 100 s: positive, so no stamp is 0, which ROS
// reads as "unset"). Scans start within [start, start + duration); odometry, /tf and ground
// truth continue to the end of the last scan's sweep, so every beam can be transformed. Every noise
// source has its own random stream derived from config.seed: odometry stream 0, laser k stream k +
// 1, so the output is a pure function of the inputs.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/core/pose.hpp"
#include "drl/replay/dataset.hpp"
#include "drl/sim/laser_simulator.hpp"
#include "drl/sim/odometry_simulator.hpp"
#include "drl/sim/random.hpp"
#include "drl/sim/ray_caster.hpp"
#include "drl/sim/trajectory_generator.hpp"

namespace drl::sim {

struct SimulatedLaser {
  std::string topic = "/scan";
  std::string frame_id = "base_laser_link";
  LaserModel model = LaserModel::nav350();
  double stamp_offset = 0.0;  // s from start_time to the first scan (desynchronises lasers)
};

/// The NAV350-like main laser on /scan.
inline SimulatedLaser frontLaser() { return SimulatedLaser{}; }

/// The Hokuyo-like rear laser on /scan_back (frame base_laser_back_link, looking backwards),
/// starting 3.7 ms after the front one so the two are never in step.
inline SimulatedLaser rearLaser() {
  SimulatedLaser l;
  l.topic = "/scan_back";
  l.frame_id = "base_laser_back_link";
  l.model = LaserModel::hokuyoRear();
  l.stamp_offset = 0.0037;
  return l;
}

struct SimulationConfig {
  double start_time = 100.0;    // stamp of trajectory time 0 (s)
  double duration = 25.0;       // s
  double odometry_rate = 25.0;  // Hz, for /tf odom -> base and /odom
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_frame = "base_footprint";
  std::string odom_topic = "/odom";
  std::vector<SimulatedLaser> lasers = {frontLaser()};
  OdometryNoise odometry_noise = OdometryNoise::fromLevel(0.02);
  std::uint64_t seed = 1;
  std::string source = "drl::sim::simulateDataset";
  /// Refuse (FreeSpaceError) when a ground-truth pose or a laser origin is not in a free cell.
  bool require_free_space = true;
};

/// A ground-truth pose (or a laser on the robot) outside the map's free space.
class FreeSpaceError : public Error {
 public:
  using Error::Error;
};

/// Ground-truth motion: state at time t (s since the start of the trajectory).
using MotionFunction = std::function<MotionState(double)>;

inline MotionFunction motionOf(const TrajectoryGenerator& generator) {
  return [&generator](double t) { return generator.at(t); };
}

/// Stamps of the scans of one laser that start within [start, start + duration).
inline std::vector<double> scanStamps(const SimulatedLaser& laser, double start_time,
                                      double duration) {
  std::vector<double> out;
  for (std::size_t k = 0;; ++k) {
    const double rel = laser.stamp_offset + static_cast<double>(k) * laser.model.scan_period;
    if (rel >= duration - 1e-9) break;
    out.push_back(start_time + rel);
  }
  return out;
}

/// Odometry stamps start_time + k / rate from k = 0 until the first one at or after `end`
/// (so the odometry, hence /tf, covers every beam of the last scan).
inline std::vector<double> odometryStamps(double start_time, double end, double rate) {
  const auto n =
      static_cast<std::size_t>(std::max(0.0, std::ceil((end - start_time) * rate - 1e-6)));
  std::vector<double> out(n + 1);
  for (std::size_t k = 0; k <= n; ++k) out[k] = start_time + static_cast<double>(k) / rate;
  return out;
}

/// Throws FreeSpaceError naming the first ground-truth pose (or laser origin) at the given
/// stamps that is not in a free cell.
inline void requireFreeSpace(const OccupancyGrid& grid, const MotionFunction& motion,
                             const std::vector<double>& stamps, const SimulationConfig& config) {
  auto describe = [&](const Eigen::Vector2d& p) {
    const int v = grid.valueAt(p);
    std::ostringstream s;
    s << "(" << p.x() << ", " << p.y() << ") is in "
      << (v == OccupancyGrid::kUnknown ? "unknown space or outside the map"
          : v >= OccupancyGrid::kOccupied
              ? "an occupied cell"
              : "a cell that is not free (value " + std::to_string(v) + ")");
    return s.str();
  };
  for (double stamp : stamps) {
    const Pose2 base = motion(stamp - config.start_time).pose;
    if (!grid.isFree(base.translation())) {
      std::ostringstream s;
      s << "the path leaves the free space: at t = " << stamp - config.start_time
        << " s the robot (" << config.base_frame << ") at " << describe(base.translation());
      throw FreeSpaceError(s.str());
    }
    for (const SimulatedLaser& l : config.lasers) {
      const Eigen::Vector2d p = (base * l.model.mount).translation();
      if (!grid.isFree(p)) {
        std::ostringstream s;
        s << "the path leaves the free space: at t = " << stamp - config.start_time << " s laser "
          << l.frame_id << " at " << describe(p);
        throw FreeSpaceError(s.str());
      }
    }
  }
}

inline void validate(const SimulationConfig& c) {
  if (!std::isfinite(c.start_time)) throw Error("simulation: start_time must be finite");
  if (!(c.duration >= 0.0) || !std::isfinite(c.duration))
    throw Error("simulation: duration must be >= 0");
  if (!(c.odometry_rate > 0.0) || !std::isfinite(c.odometry_rate)) {
    throw Error("simulation: odometry rate must be > 0");
  }
  std::set<std::string> topics, frames{c.base_frame, c.odom_frame, c.map_frame};
  if (frames.size() != 3) throw Error("simulation: map, odom and base frames must differ");
  for (const SimulatedLaser& l : c.lasers) {
    l.model.validate();
    if (!topics.insert(l.topic).second) throw Error("simulation: two lasers on topic " + l.topic);
    if (!frames.insert(l.frame_id).second)
      throw Error("simulation: frame " + l.frame_id + " used twice");
    if (!(l.stamp_offset >= 0.0)) throw Error("simulation: laser stamp offset must be >= 0");
  }
}

/// Simulates the dataset. `motion(t)` is the true state at t = stamp - start_time.
inline Dataset simulateDataset(const OccupancyGrid& grid, const MotionFunction& motion,
                               const SimulationConfig& config) {
  validate(config);
  // Scans start within the duration; the odometry runs on until the last beam of the last one
  // (a NAV350 sweep, 1440 x 86.9 us, is a little longer than its 125 ms period).
  std::vector<std::vector<double>> scan_stamps;
  double end = config.start_time + config.duration;
  for (const SimulatedLaser& l : config.lasers) {
    scan_stamps.push_back(scanStamps(l, config.start_time, config.duration));
    if (!scan_stamps.back().empty()) {
      const double sweep = static_cast<double>(static_cast<float>(l.model.time_increment)) *
                           (l.model.beam_count - 1);
      end = std::max(end, scan_stamps.back().back() + sweep);
    }
  }
  const std::vector<double> odom_stamps =
      odometryStamps(config.start_time, end, config.odometry_rate);
  std::vector<double> gt_stamps = odom_stamps;
  for (const auto& s : scan_stamps) gt_stamps.insert(gt_stamps.end(), s.begin(), s.end());
  std::sort(gt_stamps.begin(), gt_stamps.end());
  gt_stamps.erase(std::unique(gt_stamps.begin(), gt_stamps.end(),
                              [](double a, double b) { return std::abs(a - b) < 1e-9; }),
                  gt_stamps.end());
  if (config.require_free_space) requireFreeSpace(grid, motion, gt_stamps, config);

  Dataset ds;
  ds.source = config.source;
  ds.ground_truth_frame = config.map_frame;
  for (const SimulatedLaser& l : config.lasers) {
    TransformSample t;
    t.stamp = config.start_time;
    t.parent = config.base_frame;
    t.child = l.frame_id;
    t.transform = toPose3(l.model.mount);
    t.is_static = true;
    ds.transforms.push_back(t);
  }

  OdometrySimulator odometry(config.odometry_noise, makeRng(config.seed, 0));
  std::vector<OdometrySample>& odom_out = ds.odometry[config.odom_topic];
  odom_out.reserve(odom_stamps.size());
  for (double stamp : odom_stamps) {
    const OdometryReading r = odometry.update(stamp, motion(stamp - config.start_time));
    TransformSample t;
    t.stamp = stamp;
    t.parent = config.odom_frame;
    t.child = config.base_frame;
    t.transform = toPose3(r.pose);
    ds.transforms.push_back(t);
    OdometrySample o;
    o.stamp = stamp;
    o.frame_id = config.odom_frame;
    o.child_frame_id = config.base_frame;
    o.pose = t.transform;
    o.twist(0) = r.linear_velocity;  // in the child (base) frame, as nav_msgs/Odometry has it
    o.twist(5) = r.angular_velocity;
    odom_out.push_back(o);
  }

  const RayCaster caster(grid);
  auto base_pose = [&](double stamp) { return motion(stamp - config.start_time).pose; };
  for (std::size_t k = 0; k < config.lasers.size(); ++k) {
    const SimulatedLaser& l = config.lasers[k];
    std::mt19937_64 rng = makeRng(config.seed, k + 1);
    std::vector<LaserScan>& out = ds.scans[l.topic];
    out.reserve(scan_stamps[k].size());
    for (double stamp : scan_stamps[k]) {
      LaserScan scan = simulateScan(caster, base_pose, stamp, l.model, rng);
      scan.frame_id = l.frame_id;
      out.push_back(std::move(scan));
    }
  }

  ds.ground_truth.reserve(gt_stamps.size());
  for (double stamp : gt_stamps) ds.ground_truth.push_back({stamp, toPose3(base_pose(stamp))});
  return ds;
}

}  // namespace drl::sim
