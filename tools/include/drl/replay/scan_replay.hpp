#pragma once
// Replays the laser scans of a dataset as localization inputs: for each scan of the primary
// topic, the de-skewed cloud (merged with the latest scan of every other laser) in the base
// frame at the scan's reference time, and the odometry pose of the base at that time. Used by
// drl_localize, the tests and the benchmarks, so all three feed the pipeline identically.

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
  ScanReplay(const Dataset& data, std::vector<std::string> topics, ScanAssemblyConfig assembly)
      : assembler_(assembly) {
    data.fillTransformBuffer(tf_);
    for (const char* which : {"target", "fixed"}) {
      const std::string& f = which[0] == 't' ? assembly.target_frame : assembly.fixed_frame;
      if (!tf_.hasFrame(f))
        throw Error("dataset has no frame '" + f + "' (the " + which + " frame)");
    }
    if (topics.empty()) throw Error("scan replay: no scan topic given");
    for (const auto& t : topics) {
      auto it = data.scans.find(t);
      if (it == data.scans.end()) {
        std::string known;
        for (const auto& [name, s] : data.scans) known += " " + name;
        throw Error("dataset has no scan topic '" + t + "' (it has:" + known + ")");
      }
      streams_.push_back(&it->second);
    }
    cursor_.assign(streams_.size(), 0);
    base_ = tf_.frameId(assembly.target_frame);
    odom_ = tf_.frameId(assembly.fixed_frame);
  }

  std::size_t size() const { return streams_.front()->size(); }
  const LaserScan& scan(std::size_t k) const { return (*streams_.front())[k]; }
  const TransformBuffer& transforms() const { return tf_; }

  /// Input for primary scan k (k increasing). Throws drl::TransformError when the odometry
  /// does not cover the scan (typically the first or last scan of a recording).
  ReplayInput input(std::size_t k) {
    const LaserScan& s = scan(k);
    ReplayInput in;
    others_.clear();
    for (std::size_t j = 1; j < streams_.size(); ++j) {
      const auto& other = *streams_[j];
      while (cursor_[j] + 1 < other.size() && other[cursor_[j] + 1].stamp <= s.stamp) ++cursor_[j];
      others_.push_back(other.empty() ? nullptr : &other[cursor_[j]]);
    }
    in.stamp = assembler_.assembleMerged(s, others_, merge_window, tf_, cloud_, &no_return_);
    in.odometry = tf_.lookup(odom_, base_, in.stamp);
    in.cloud = &cloud_;
    in.no_return_ends = &no_return_;
    return in;
  }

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
