#pragma once
// 6 DoF tracking with a tilting 2D laser against a 3D point-cloud map (the ship_interior_corner
// setup: a Hokuyo on a tilting mount on a tracked robot that climbs a pallet). The composition
// of existing pieces, shared by tools/drl_track_tilting_laser and its test:
//   scans -> SweepAssembler (per-beam de-skew through the transform buffer, one cloud per tilt
//   stroke, robot base frame at the stroke's last scan)
//   -> preprocessing (robot body cut away, range, voxel grid, seeded random sample; paper
//   section 2.2) -> Localizer: odometry guess (odom -> base_footprint), Icp3<PointToPlane>
//   tracking over a voxel-hash map built once, Icp3<PointToPlane> recovery with a wider reach,
//   EuclideanValidator (paper sections 2.3-2.5).
// This is not a general 6 DoF localizer: it fixes the stages this sensor needs and leaves the
// choice of policies to its caller through the Localizer type below.

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "drl/core/point_cloud.hpp"
#include "drl/core/transform_buffer.hpp"
#include "drl/filters/crop_box.hpp"
#include "drl/filters/filter_chain.hpp"
#include "drl/filters/normal_estimation.hpp"
#include "drl/filters/random_sample.hpp"
#include "drl/filters/range_filter.hpp"
#include "drl/filters/voxel_grid.hpp"
#include "drl/pipeline/localizer.hpp"
#include "drl/registration/icp_3d.hpp"
#include "drl/replay/dataset.hpp"
#include "drl/search/spatial_map.hpp"
#include "drl/search/voxel_hash.hpp"
#include "drl/sensors/sweep_assembler.hpp"

namespace drl {

/// Sweep cloud (robot base frame) -> registration points: cut the robot's own body away, keep
/// a range, voxel grid, seeded random sample. Buffers are reused.
class SweepPreprocessor {
 public:
  using Vec = Eigen::Vector3f;
  using Chain = FilterChain<Vec, CropBox, RangeFilter, VoxelGrid<3>, RandomSample>;
  Chain chain;

  SweepPreprocessor() = default;
  explicit SweepPreprocessor(Chain c) : chain(std::move(c)) {}

  template <Cloud C>
  void apply(const C& in, std::vector<Vec>& out) {
    const std::size_t n = cloudSize(in);
    points_.clear();
    points_.reserve(n);
    for (std::size_t i = 0; i < n; ++i) points_.push_back(cloudPoint(in, i));
    chain.apply(points_, out);
  }

 private:
  std::vector<Vec> points_;
};

namespace detail {

/// A stage's ICP for tilting-laser sweeps: `reach` is the correspondence distance (m),
/// `max_time` in s, `huber_scale` in m. The convergence thresholds and the information ratio
/// are those both stages share (see TiltingLaserTrackingConfig).
inline Icp3Config sweepIcpConfig(float reach, int max_iterations, double max_time,
                                 double huber_scale) {
  Icp3Config c;
  c.max_correspondence_distance = reach;
  c.max_iterations = max_iterations;
  c.max_time = max_time;
  c.translation_epsilon = 1e-4;
  c.rotation_epsilon = 1e-4;
  c.relative_error_epsilon = 1e-4;
  c.kernel = RobustKernel{RobustKernelType::Huber, huber_scale};
  c.min_information_ratio = 1e-3;
  return c;
}

}  // namespace detail

struct TiltingLaserTrackingConfig {
  std::string scan_topic = "/guardian/laser_tilt_front";
  SweepAssemblyConfig sweep = [] {
    SweepAssemblyConfig c;
    c.scan.target_frame = "base_footprint";
    c.scan.fixed_frame = "odom";
    c.mode = SweepMode::HalfSweep;
    c.window = 8.0;  // a stalled tilt still yields a cloud (a stroke takes 4.8 s)
    return c;
  }();
  /// The robot's body in the base frame (the Guardian is about 1.2 x 0.6 m with its tracks,
  /// the tilting laser's low beams graze its front): points inside are dropped.
  Eigen::Vector3f body_min{-0.75f, -0.45f, -0.05f};
  Eigen::Vector3f body_max{0.45f, 0.45f, 0.70f};
  float min_range = 0.0f, max_range = 15.0f;  // from the base origin (m)
  float voxel = 0.05f;
  std::size_t max_points = 1500;
  std::uint64_t seed = 42;
  float map_resolution = 0.05f;  // voxel-hash cells (m)
  /// Recompute the map normals by PCA (k nearest within a radius) instead of trusting the
  /// file's: ship_interior_corner_slam.pcd's normals are not unit vectors (only about a third
  /// are within 1 % of unit length, 2 329 are longer than 2) and many do not match the
  /// surface (floor points with normals tilted 45 degrees), which point-to-plane ICP cannot
  /// survive. 16 neighbours within 0.1 m at the map's ~2 cm spacing is a ~5 cm patch.
  bool recompute_map_normals = true;
  std::size_t map_normal_neighbours = 16;
  float map_normal_radius = 0.1f;
  // ICP: the sweep is dominated by the floor in front of the robot (most beams tilt down), the
  // two walls of the corner hold about a tenth of the points, so the weakest motions get
  // 0.4-0.7 % of the strongest's information on the static start sweeps (Icp3's default
  // 1 % threshold would call every sweep degenerate); 0.1 % still catches a lone plane.
  // The voxel-hash correspondences change in steps, so the error plateaus at ~1e-4 relative.
  // The two stages differ in reach, effort and Huber scale only (see sweepIcpConfig).
  Icp3Config tracking = detail::sweepIcpConfig(0.25f, 50, 0.2, 0.05);
  Icp3Config recovery = detail::sweepIcpConfig(0.6f, 100, 0.5, 0.1);
  // Validation: the SLAM map lacks much of the floor and the clutter the laser sees, so at the
  // registered pose of the start sweeps (robot still) only 45-50 % of the points are within
  // 5 cm of a map point, 60-65 % within 10 cm, and a quarter are more than 20 cm away. The
  // inlier distance is 10 cm and the ratios sit below what a correct pose gets.
  LocalizerConfig localizer = [] {
    LocalizerConfig c;
    // One update per tilt stroke (4.8 s): lost after three failed strokes in a row.
    c.escalation.lost_after_failures = 3;
    c.escalation.lost_after_time = 15.0;
    c.tracking_validation.inlier_distance = 0.1f;
    c.tracking_validation.min_inlier_ratio = 0.45;
    c.tracking_validation.max_inlier_rmse = 0.06;
    c.tracking_validation.max_correction_translation = 0.3;
    c.tracking_validation.max_correction_rotation = radians(10.0);
    c.recovery_validation.inlier_distance = 0.1f;
    c.recovery_validation.min_inlier_ratio = 0.5;
    c.recovery_validation.max_inlier_rmse = 0.05;
    c.recovery_validation.max_correction_translation = 1.0;
    c.recovery_validation.max_correction_rotation = radians(30.0);
    return c;
  }();
};

using TiltingLaserMap = SpatialMap<VoxelHash3>;
using TiltingLaserLocalizer =
    Localizer<Policies<WithMap<TiltingLaserMap>, WithPreprocessor<SweepPreprocessor>,
                       WithTracking<Icp3<PointToPlane>>, WithRecovery<Icp3<PointToPlane>>>>;

/// The map with its voxel-hash search built once, reaching as far as the recovery does.
inline TiltingLaserMap makeTiltingLaserMap(const PointCloud& cloud,
                                           const TiltingLaserTrackingConfig& c) {
  TiltingLaserMap map;
  if (c.recompute_map_normals) {
    // Points without a PCA normal (isolated, or on a line) are dropped.
    NormalEstimation ne(c.map_normal_neighbours, c.map_normal_radius);
    ne.filter(cloud.points, map.points);
    map.normals = ne.normals();
  } else {
    if (!cloud.hasNormals())
      throw Error("tilting laser tracking: the map needs normals (point-to-plane ICP)");
    map.points = cloud.points;
    map.normals = cloud.normals;
    for (Eigen::Vector3f& n : map.normals) {
      if (!(n.norm() > 0.0f) || !n.allFinite())
        throw Error("tilting laser tracking: the map has a zero or non-finite normal");
      n.normalize();
    }
  }
  if (map.points.empty()) throw Error("tilting laser tracking: the map has no usable point");
  map.search.resolution = c.map_resolution;
  map.build(
      std::max(c.tracking.max_correspondence_distance, c.recovery.max_correspondence_distance));
  return map;
}

inline TiltingLaserLocalizer makeTiltingLaserLocalizer(const PointCloud& map,
                                                       const TiltingLaserTrackingConfig& c) {
  SweepPreprocessor pre(SweepPreprocessor::Chain(
      CropBox(c.body_min, c.body_max, /*negative=*/true), RangeFilter{c.min_range, c.max_range},
      VoxelGrid<3>(c.voxel), RandomSample(c.max_points, c.seed)));
  return TiltingLaserLocalizer(makeTiltingLaserMap(map, c), std::move(pre),
                               Icp3<PointToPlane>(c.tracking), Icp3<PointToPlane>(c.recovery),
                               c.localizer);
}

/// One localizer update of a replay, with the sweep that fed it.
struct TiltingLaserUpdate {
  UpdateReport report;
  std::size_t sweep_scans = 0;
  std::size_t sweep_points = 0;
  double sweep_start = 0.0, sweep_end = 0.0;
  double assembly_seconds = 0.0;  // assembling the sweep's scans (summed over its scans)
};

struct TiltingLaserReplaySummary {
  std::size_t scans = 0, scans_skipped = 0;  // skipped: transforms did not cover them
  std::size_t sweeps = 0;
  std::size_t counts[6] = {0, 0, 0, 0, 0, 0};  // per Status
  bool ever_lost = false;
  double assembly_seconds = 0.0, update_seconds = 0.0;
};

/// Replays the dataset's tilting-laser scans: every completed sweep is one update at the
/// sweep's reference time, with the odometry (fixed -> target frame) at that time. The pose
/// of the base in the map at the first sweep is `initial`. `on_update` sees every update.
inline TiltingLaserReplaySummary replayTiltingLaser(
    const Dataset& data, const TransformBuffer& tf, TiltingLaserLocalizer& loc,
    const TiltingLaserTrackingConfig& c, const Pose3& initial,
    const std::function<void(const TiltingLaserUpdate&)>& on_update) {
  const auto it = data.scans.find(c.scan_topic);
  if (it == data.scans.end())
    throw Error("tilting laser tracking: the dataset has no scan topic '" + c.scan_topic + "'");
  using Clock = std::chrono::steady_clock;
  SweepAssembler assembler(c.sweep);
  const FrameId target = tf.frameId(c.sweep.scan.target_frame);
  const FrameId fixed = tf.frameId(c.sweep.scan.fixed_frame);
  TiltingLaserReplaySummary summary;
  TiltingLaserUpdate update;
  double assembly = 0.0;
  bool initialised = false;
  for (const LaserScan& scan : it->second) {
    ++summary.scans;
    const auto t0 = Clock::now();
    bool done = false;
    try {
      done = assembler.add(scan, tf);
    } catch (const TransformError&) {
      ++summary.scans_skipped;  // before the first / after the last transform
      continue;
    }
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    assembly += dt;
    summary.assembly_seconds += dt;
    if (!done) continue;
    ++summary.sweeps;
    const double stamp = assembler.referenceTime();
    const Pose3 odometry = tf.lookup(fixed, target, stamp);
    if (!initialised) {
      loc.setPose(initial, stamp);
      initialised = true;
    }
    update.report = loc.update(assembler.cloud(), odometry, stamp);
    update.sweep_scans = assembler.scans();
    update.sweep_points = assembler.cloud().size();
    update.sweep_start = assembler.startTime();
    update.sweep_end = assembler.endTime();
    update.assembly_seconds = assembly;
    assembly = 0.0;
    summary.update_seconds += update.report.timings.total;
    ++summary.counts[static_cast<int>(update.report.status)];
    summary.ever_lost = summary.ever_lost || update.report.status == Status::Lost;
    if (on_update) on_update(update);
  }
  return summary;
}

}  // namespace drl
