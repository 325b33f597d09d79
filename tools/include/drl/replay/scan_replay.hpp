#pragma once
// Replays the laser scans of a dataset as localization inputs: for each scan of the primary
// topic, the de-skewed cloud (merged with the latest scan of every other laser) in the base
// frame at the scan's reference time, and the odometry pose of the base at that time. Used by
// drl_localize, the tests and the benchmarks, so all three feed the pipeline identically.
// Compiled once, in the project's drl_replay library (tools/src/scan_replay.cpp).

#include <optional>
#include <string>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/core/transform_buffer.hpp"
#include "drl/replay/dataset.hpp"
#include "drl/sensors/scan_assembler.hpp"

namespace drl {

struct ReplayInput {
  double stamp = 0.0;                 // reference time of the cloud and the odometry
  const PointCloud* cloud = nullptr;  // valid until the next call
  // Far ends of the beams that returned nothing (base frame; with the assembly's
  // no_return_range > 0, else empty); valid until the next call.
  const std::vector<Eigen::Vector3f>* no_return_ends = nullptr;
  Pose3 odometry = Pose3::Identity();  // base in the odometry frame at `stamp`
};

class ScanReplay {
 public:
  /// Scans older than this (s) relative to the primary scan are not merged.
  double merge_window = 0.2;

  /// `topics` must name scan topics of `data`; the first paces the updates. `assembly`'s
  /// target/fixed frames are the base and odometry frames.
  ScanReplay(const Dataset& data, std::vector<std::string> topics, ScanAssemblyConfig assembly);

  std::size_t size() const { return streams_.front()->size(); }
  const LaserScan& scan(std::size_t k) const { return (*streams_.front())[k]; }
  const TransformBuffer& transforms() const { return tf_; }

  /// Input for primary scan k (k increasing). Throws drl::TransformError when the odometry
  /// does not cover the scan (typically the first or last scan of a recording).
  ReplayInput input(std::size_t k);

  /// input(k), or nothing when the odometry does not cover scan k: for replays that skip the
  /// scans at the ends of a recording instead of stopping.
  std::optional<ReplayInput> inputIfCovered(std::size_t k) {
    try {
      return input(k);
    } catch (const TransformError&) {
      return std::nullopt;
    }
  }

 private:
  TransformBuffer tf_;
  ScanAssembler assembler_;
  std::vector<const std::vector<LaserScan>*> streams_;
  std::vector<std::size_t> cursor_;
  FrameId base_ = -1, odom_ = -1;
  PointCloud cloud_;
  std::vector<Eigen::Vector3f> no_return_;
  std::vector<const LaserScan*> others_;  // the latest scan of each other laser
};

}  // namespace drl
