#pragma once
// The data of a drl dataset (what tools/rosbag_to_dataset writes from a ROS 1 bag and what the
// simulators write): laser scans, transforms, odometry, ground truth and point cloud streams
// whose frames stay on disk until they are loaded. docs/dataset_format.md describes the files;
// drl/replay/dataset.hpp brings the reader and the writer too.

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/laser_scan.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/transform_buffer.hpp"
#include "drl/io/cloud_file.hpp"
#include "drl/replay/dataset_format.hpp"
#include "drl/replay/tum_trajectory.hpp"

namespace drl {

struct TransformSample {
  double stamp = 0.0;
  std::string parent;
  std::string child;
  Pose3 transform = Pose3::Identity();  // maps child-frame points into the parent frame
  bool is_static = false;
};

struct OdometrySample {
  double stamp = 0.0;
  std::string frame_id;
  std::string child_frame_id;
  Pose3 pose = Pose3::Identity();
  Eigen::Matrix<double, 6, 1> twist = Eigen::Matrix<double, 6, 1>::Zero();  // vx vy vz wx wy wz
  Eigen::Matrix<double, 6, 6> pose_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> twist_covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

/// One frame of a point cloud stream: what the dataset says about it. The points stay on disk
/// until Dataset::loadCloud reads them (300 depth frames of 200 000 points are 720 MB).
struct CloudFrame {
  double stamp = 0.0;
  std::string frame_id;
  std::string file;  // path of the frame's binary file (drl/io/cloud_file.hpp)
  std::size_t points = 0;
  bool has_normals = false;
  bool has_intensities = false;
};

/// A loaded cloud frame.
struct StampedCloud {
  double stamp = 0.0;
  std::string frame_id;
  PointCloud cloud;
};

struct Dataset {
  std::string source;                                           // bag path or "simulated ..."
  std::map<std::string, std::vector<LaserScan>> scans;          // topic -> scans in stamp order
  std::vector<TransformSample> transforms;                      // /tf and /tf_static, in file order
  std::map<std::string, std::vector<OdometrySample>> odometry;  // topic -> messages
  Trajectory ground_truth;                                      // empty when none was recorded
  std::string ground_truth_frame;                               // frame of the ground truth poses
  std::map<std::string, std::vector<CloudFrame>> clouds;        // topic -> frames in stamp order

  /// Fills a transform buffer with every transform of the dataset.
  void fillTransformBuffer(TransformBuffer& buffer) const;

  /// Reads frame `index` of cloud stream `topic` from disk. Throws drl::Error naming the file
  /// when it is missing, truncated or does not match the dataset's index.
  StampedCloud loadCloud(const std::string& topic, std::size_t index) const;
  /// The same into `out`, reusing its buffers: replaying a stream does not allocate once the
  /// largest frame has been seen.
  void loadCloud(const std::string& topic, std::size_t index, StampedCloud& out) const;

  /// Writes `cloud` as the next frame of stream `topic` under `directory` (the dataset
  /// directory that writeDataset will then be given) and appends its CloudFrame. Frames go to
  /// disk one at a time, so a long stream never has to be held in memory.
  const CloudFrame& appendCloud(const std::string& directory, const std::string& topic,
                                double stamp, const std::string& frame_id, const PointCloud& cloud);
};

inline void Dataset::fillTransformBuffer(TransformBuffer& buffer) const {
  for (const auto& s : transforms) {
    if (s.is_static) {
      buffer.setStatic(s.parent, s.child, s.transform);
    } else {
      buffer.add(s.parent, s.child, s.stamp, s.transform);
    }
  }
}

inline void Dataset::loadCloud(const std::string& topic, std::size_t index,
                               StampedCloud& out) const {
  const auto it = clouds.find(topic);
  if (it == clouds.end()) throw Error("dataset: no cloud stream '" + topic + "'");
  if (index >= it->second.size()) {
    throw Error("dataset: cloud stream '" + topic + "' has " + std::to_string(it->second.size()) +
                " frames, frame " + std::to_string(index) + " requested");
  }
  const CloudFrame& f = it->second[index];
  const CloudFileHeader h = readCloudFile(f.file, out.cloud);
  // The index was checked when the dataset was opened; the file may have been replaced since.
  // Stamps are compared to 2 us: the index holds nanoseconds, a double at the current epoch
  // resolves 0.24 us.
  if (h.points != f.points || h.has_normals != f.has_normals ||
      h.has_intensities != f.has_intensities || !(std::abs(h.stamp - f.stamp) <= 2e-6)) {
    throw Error("dataset '" + f.file + "': header (stamp " + std::to_string(h.stamp) + ", " +
                std::to_string(h.points) + " points) does not match the stream index (stamp " +
                std::to_string(f.stamp) + ", " + std::to_string(f.points) + " points)");
  }
  out.stamp = f.stamp;
  out.frame_id = f.frame_id;
}

inline StampedCloud Dataset::loadCloud(const std::string& topic, std::size_t index) const {
  StampedCloud out;
  loadCloud(topic, index, out);
  return out;
}

inline const CloudFrame& Dataset::appendCloud(const std::string& directory,
                                              const std::string& topic, double stamp,
                                              const std::string& frame_id,
                                              const PointCloud& cloud) {
  namespace fs = std::filesystem;
  namespace d = dataset_detail;
  d::checkTopic(topic, "cloud");
  if (!std::isfinite(stamp)) throw Error("appendCloud: non-finite stamp on '" + topic + "'");
  (void)d::frameToken(frame_id, "cloud stream '" + topic + "'");  // rejects whitespace early
  std::vector<CloudFrame>& frames = clouds[topic];
  if (!frames.empty() && stamp < frames.back().stamp) {
    throw Error("appendCloud: frame " + std::to_string(frames.size()) + " of '" + topic +
                "' is older than the previous one (clouds must be in stamp order)");
  }
  const fs::path dir = fs::path(directory) / d::cloudStreamDir(topic);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) {
    throw Error("appendCloud: cannot create directory '" + dir.string() + "'");
  }
  CloudFrame f;
  f.stamp = stamp;
  f.frame_id = frame_id;
  f.file = (dir / d::cloudFrameFileName(frames.size())).string();
  writeCloudFile(f.file, stamp, cloud);
  f.points = cloud.size();
  f.has_normals = !cloud.empty() && cloud.normals.size() == cloud.size();
  f.has_intensities = !cloud.empty() && cloud.intensities.size() == cloud.size();
  frames.push_back(std::move(f));
  return frames.back();
}

}  // namespace drl
