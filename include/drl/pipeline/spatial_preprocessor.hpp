#pragma once
// Sensor-cloud preprocessing for 6 DoF (paper section 2.2), fused into one pass so that a full
// 640 x 480 depth frame (~200 000 valid points) costs well under a millisecond:
//   stride sample -> range (sensor frame) -> sensor -> base transform -> crop box (base frame)
//   -> voxel grid (centroids) -> seeded random sample to max_points.
// Why this order: a depth frame holds 50 - 150 points per 5 cm voxel at 2 - 4 m, far more than a
// centroid needs, so a stride on the raw (row-major pixel order) cloud first divides the work
// by `stride` while still leaving tens of points per voxel (the centroid still averages the
// z^2 depth noise); only the kept points are read, tested and transformed. The voxel grid is a
// VoxelTable reused across frames (generation stamps instead of clearing) sized for the
// voxels, not the points: a few thousand occupied voxels per frame fit
// a table that stays in cache, instead of a 200 000-point hash map rebuilt each frame.
// Once warm nothing allocates.
//
// No sensor normals are computed: the tracking objectives of the ready-made localizer (point-
// to-plane / point-to-point ICP) use the map's normals, and Gicp computes its own source
// covariances from the points.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "drl/core/cloud_traits.hpp"
#include "drl/core/error.hpp"
#include "drl/core/floor_to_int.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/voxel_table.hpp"
#include "drl/filters/crop_box.hpp"
#include "drl/filters/random_sample.hpp"
#include "drl/pipeline/spatial_preprocess_config.hpp"

namespace drl {

class SpatialPreprocessor {
 public:
  using Vec = Eigen::Vector3f;

  SpatialPreprocessor() : SpatialPreprocessor(SpatialPreprocessConfig{}) {}
  explicit SpatialPreprocessor(const SpatialPreprocessConfig& c)
      : config_(c), sample_(c.max_points, c.seed) {
    c.validate();
    if (c.crop) crop_ = CropBox(c.crop_min, c.crop_max, c.crop_negative);
    inv_leaf_ = 1.0f / c.voxel_size;
    table_.reserve(kInitialVoxels);
  }

  const SpatialPreprocessConfig& config() const { return config_; }

  /// Pose of the sensor (the cloud's frame) in the robot base frame; identity when the cloud
  /// is already in the base frame. Set it before each update when it changes.
  void setSensorPose(const Pose3& sensor_in_base) {
    if (!isFinite(sensor_in_base)) throw Error("spatial preprocessing: sensor pose must be finite");
    R_ = sensor_in_base.linear().cast<float>();
    t_ = sensor_in_base.translation().cast<float>();
  }

  /// Origin of the sensor in the base frame (where the map updater's rays start).
  Eigen::Vector3d sensorOrigin() const { return t_.cast<double>(); }

  /// The random sample's size and a new one for the next apply(): what the Localizer's time
  /// budget adapts (drl/pipeline/update_time_budget.hpp).
  std::size_t maxPoints() const { return sample_.maxPoints(); }
  void setMaxPoints(std::size_t n) { sample_.setMaxPoints(n); }

  /// Points that survived the stride, range and crop tests in the last call (before voxels).
  std::size_t keptBeforeVoxels() const { return kept_; }
  /// Occupied voxels in the last call (before the random sample).
  std::size_t voxels() const { return centroids_.size(); }

  /// out = preprocessed points of `in`, in the base frame.
  template <Cloud C>
  void apply(const C& in, std::vector<Vec>& out);

 private:
  // A few thousand occupied voxels per frame: the table starts with room for 8192 and grows
  // (warm-up only) when a frame has more.
  static constexpr std::size_t kInitialVoxels = 1u << 13;

  /// Voxel accumulation of the kept points into sums_.
  template <Cloud C>
  void accumulate(const C& in);

  SpatialPreprocessConfig config_;
  CropBox crop_;
  RandomSample sample_;
  Eigen::Matrix3f R_ = Eigen::Matrix3f::Identity();
  Eigen::Vector3f t_ = Eigen::Vector3f::Zero();
  float inv_leaf_ = 25.0f;
  VoxelTable<std::uint64_t> table_;    // packed voxel key -> index into sums_ (first-seen order)
  std::vector<Eigen::Vector4f> sums_;  // x, y, z, count per voxel
  std::vector<Vec> centroids_;
  std::size_t kept_ = 0;
};

// ---------------------------------------------------------------------------------------------

template <Cloud C>
void SpatialPreprocessor::accumulate(const C& in) {
  table_.clear();
  sums_.clear();
  kept_ = 0;
  const std::size_t n = cloudSize(in);
  const float lo2 = config_.min_range * config_.min_range;
  const float hi2 = config_.max_range * config_.max_range;
  // Voxel keys are packed into 64 bits (detail::VoxelKey: +-2^20 voxels, 42 km at 4 cm and
  // 1 km at 1 mm from the base); points beyond are dropped. The packed key keeps a table slot
  // at 16 bytes: each kept point probes one slot at random, and those reads are a fifth of the
  // loop's time (perf).
  constexpr auto kKeyLimit = static_cast<float>(detail::VoxelKey::kLimit);
  // Written on scalars: this loop runs for every kept pixel (~40 000 per 640 x 480 frame at
  // stride 5), and the scalar form compiles to a quarter fewer instructions than the Eigen one
  // (callgrind: 117 -> 87 per point, table insert not counted).
  const float r00 = R_(0, 0), r01 = R_(0, 1), r02 = R_(0, 2), r10 = R_(1, 0), r11 = R_(1, 1),
              r12 = R_(1, 2), r20 = R_(2, 0), r21 = R_(2, 1), r22 = R_(2, 2);
  const float tx = t_.x(), ty = t_.y(), tz = t_.z();
  for (std::size_t i = 0; i < n; i += config_.stride) {
    const Vec s = cloudPoint(in, i);
    const float sx = s.x(), sy = s.y(), sz = s.z();
    const float d2 = sx * sx + sy * sy + sz * sz;
    if (!(d2 >= lo2 && d2 <= hi2)) continue;  // also drops NaN / inf
    const Vec p(r00 * sx + r01 * sy + r02 * sz + tx, r10 * sx + r11 * sy + r12 * sz + ty,
                r20 * sx + r21 * sy + r22 * sz + tz);
    if (config_.crop && !crop_.keeps(p)) continue;
    const float fx = p.x() * inv_leaf_, fy = p.y() * inv_leaf_, fz = p.z() * inv_leaf_;
    // floor(f) strictly inside (-kKeyLimit, kKeyLimit), as a test on f itself.
    if (!(fx >= 1.0f - kKeyLimit && fx < kKeyLimit && fy >= 1.0f - kKeyLimit && fy < kKeyLimit &&
          fz >= 1.0f - kKeyLimit && fz < kKeyLimit))
      continue;
    ++kept_;
    const auto [index, inserted] =
        table_.insert(detail::VoxelKey::pack(floorToInt(fx), floorToInt(fy), floorToInt(fz)),
                      static_cast<std::uint32_t>(sums_.size()));
    if (inserted) {
      sums_.emplace_back(p.x(), p.y(), p.z(), 1.0f);
    } else {
      // Added coordinate by coordinate: a Vector4f built from the point is assembled on the
      // stack and read back as one 16-byte load, which stalls on store forwarding (perf
      // showed a fifth of this loop's samples there).
      Eigen::Vector4f& sum = sums_[index];
      sum.x() += p.x();
      sum.y() += p.y();
      sum.z() += p.z();
      sum.w() += 1.0f;
    }
  }
}

template <Cloud C>
void SpatialPreprocessor::apply(const C& in, std::vector<Vec>& out) {
  accumulate(in);
  centroids_.clear();
  for (const Eigen::Vector4f& s : sums_) centroids_.push_back(s.head<3>() / s.w());
  sample_.filter(centroids_, out);
}

}  // namespace drl
