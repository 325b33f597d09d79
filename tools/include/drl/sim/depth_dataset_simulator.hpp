#pragma once
// Writes a simulated depth-camera dataset (what tools/drl_simulate_depth writes): a handheld or
// flying Kinect-like camera moving over a point map, one depth cloud per frame.
//
// Contents (names configurable, defaults shown):
//  * cloud stream /camera/depth/points in frame camera_depth_optical_frame (z forward, x right,
//    y down), one frame every 1 / rate s from start_time, the valid pixels with depth noise;
//  * /tf_static camera_link -> camera_depth_optical_frame (the fixed rotation opticalFromLink);
//  * ground truth: the exact map -> camera_link pose at every frame stamp (frame "map");
//  * no odometry by default: a handheld camera has none, and the localizer runs with a
//    constant-position or constant-velocity prediction. With `odometry`, a noisy odom ->
//    camera_link /tf stream and /odom messages at the frame stamps, identity at the first
//    frame (see OdometryNoise6 below), to test odometry-aided tracking.
//
// Frames are written to disk as they are rendered (Dataset::appendCloud), so memory stays at
// one frame whatever the length. Noise streams: frame k draws from makeRng(seed, k + 1), the
// odometry from makeRng(seed, 0), so every frame is a pure function of (map, pose, seed, k).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/replay/dataset.hpp"
#include "drl/sim/depth_camera.hpp"
#include "drl/sim/random.hpp"
#include "drl/sim/surfel_map.hpp"

namespace drl::sim {

/// 6 DoF odometry noise: the true increment between frames with its translation scaled by
/// (1 + sigma n) plus isotropic noise sigma |dt| n3, and its rotation vector scaled by
/// (1 + sigma n) plus isotropic noise sigma (|dtheta| + 0.05 rad/m |dt|) n3 (n standard
/// normal, n3 a 3-vector of them). sigma = 0 gives the exact relative motion.
struct OdometryNoise6 {
  double sigma = 0.02;

  Pose3 perturb(const Pose3& delta, std::mt19937_64& rng) const {
    const auto n3 = [&] {
      return Eigen::Vector3d(standardNormal(rng), standardNormal(rng), standardNormal(rng));
    };
    const Eigen::Vector3d dt = delta.translation();
    const Eigen::AngleAxisd aa(delta.linear());
    const Eigen::Vector3d dr = aa.angle() * aa.axis();
    const double st = standardNormal(rng), sr = standardNormal(rng);
    const Eigen::Vector3d nt = n3(), nr = n3();
    const Eigen::Vector3d t = dt * (1.0 + sigma * st) + sigma * dt.norm() * nt;
    const Eigen::Vector3d r = dr * (1.0 + sigma * sr) + sigma * (dr.norm() + 0.05 * dt.norm()) * nr;
    Pose3 out = Pose3::Identity();
    if (r.norm() > 0.0)
      out.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
    out.translation() = t;
    return out;
  }
};

struct DepthSimulationConfig {
  double start_time = 100.0;  // stamp of frame 0 (s)
  double rate = 30.0;         // Hz
  std::size_t frames = 300;
  std::string map_frame = "map";
  std::string camera_frame = "camera_link";
  std::string optical_frame = "camera_depth_optical_frame";
  std::string topic = "/camera/depth/points";
  DepthCameraModel camera = DepthCameraModel::kinect();
  std::uint64_t seed = 1;
  bool odometry = false;
  OdometryNoise6 odometry_noise;
  std::string odom_frame = "odom";
  std::string odom_topic = "/odom";
  std::string source = "drl::sim::simulateDepthDataset";
};

struct DepthSimulationStats {
  std::size_t frames = 0;
  std::size_t min_points = 0, max_points = 0;
  double mean_points = 0.0;
  double render_seconds = 0.0;  // rendering + noise, not writing
  double write_seconds = 0.0;
};

/// map -> camera_link at t seconds from the start.
using CameraMotionFunction = std::function<Pose3(double)>;
/// Called after frame k was rendered (to write previews, print progress...).
using DepthFrameCallback = std::function<void(std::size_t, const DepthCamera&, const PointCloud&)>;

/// Renders config.frames frames into `directory` and writes the dataset there; returns the
/// dataset as written (cloud frames on disk).
inline Dataset simulateDepthDataset(const SurfelMap& map, const CameraMotionFunction& motion,
                                    const DepthSimulationConfig& config,
                                    const std::string& directory,
                                    DepthSimulationStats* stats = nullptr,
                                    const DepthFrameCallback& on_frame = {}) {
  if (!(config.rate > 0.0) || !std::isfinite(config.rate)) {
    throw Error("depth simulation: rate must be > 0");
  }
  if (!std::isfinite(config.start_time)) throw Error("depth simulation: start_time must be finite");
  if (config.frames == 0) throw Error("depth simulation: need at least one frame");
  if (config.camera_frame == config.optical_frame || config.camera_frame == config.map_frame ||
      config.optical_frame == config.map_frame ||
      (config.odometry &&
       (config.odom_frame == config.camera_frame || config.odom_frame == config.map_frame ||
        config.odom_frame == config.optical_frame))) {
    throw Error("depth simulation: map, odom, camera and optical frames must differ");
  }
  if (!(config.odometry_noise.sigma >= 0.0)) {
    throw Error("depth simulation: odometry noise must be >= 0");
  }
  DepthCamera camera(config.camera);
  Dataset ds;
  ds.source = config.source;
  ds.ground_truth_frame = config.map_frame;
  TransformSample optical;
  optical.stamp = config.start_time;
  optical.parent = config.camera_frame;
  optical.child = config.optical_frame;
  optical.transform = opticalFromLink();
  optical.is_static = true;
  ds.transforms.push_back(optical);

  DepthSimulationStats st;
  st.min_points = std::numeric_limits<std::size_t>::max();
  std::mt19937_64 odom_rng = makeRng(config.seed, 0);
  Pose3 odom = Pose3::Identity(), previous = Pose3::Identity();
  PointCloud cloud;
  const Pose3 link_to_optical = opticalFromLink();
  for (std::size_t k = 0; k < config.frames; ++k) {
    const double t = static_cast<double>(k) / config.rate;
    const double stamp = config.start_time + t;
    const Pose3 pose = motion(t);
    if (!isFinite(pose))
      throw Error("depth simulation: non-finite camera pose at t = " + std::to_string(t));
    std::mt19937_64 rng = makeRng(config.seed, k + 1);
    const auto t0 = std::chrono::steady_clock::now();
    camera.capture(map, pose * link_to_optical, rng, cloud);
    const auto t1 = std::chrono::steady_clock::now();
    ds.appendCloud(directory, config.topic, stamp, config.optical_frame, cloud);
    const auto t2 = std::chrono::steady_clock::now();
    st.render_seconds += std::chrono::duration<double>(t1 - t0).count();
    st.write_seconds += std::chrono::duration<double>(t2 - t1).count();
    st.min_points = std::min(st.min_points, cloud.size());
    st.max_points = std::max(st.max_points, cloud.size());
    st.mean_points += static_cast<double>(cloud.size());
    ds.ground_truth.push_back({stamp, pose});
    if (config.odometry) {
      if (k > 0) odom = odom * config.odometry_noise.perturb(previous.inverse() * pose, odom_rng);
      odom = orthonormalized(odom);
      previous = pose;
      TransformSample tf;
      tf.stamp = stamp;
      tf.parent = config.odom_frame;
      tf.child = config.camera_frame;
      tf.transform = odom;
      ds.transforms.push_back(tf);
      OdometrySample o;
      o.stamp = stamp;
      o.frame_id = config.odom_frame;
      o.child_frame_id = config.camera_frame;
      o.pose = odom;
      ds.odometry[config.odom_topic].push_back(o);
    }
    if (on_frame) on_frame(k, camera, cloud);
  }
  st.frames = config.frames;
  st.mean_points /= static_cast<double>(config.frames);
  writeDataset(ds, directory);
  if (stats) *stats = st;
  return ds;
}

}  // namespace drl::sim
