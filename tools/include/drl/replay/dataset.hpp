#pragma once
// drl's on-disk dataset: what tools/rosbag_to_dataset writes from a ROS 1 bag and what the
// simulator writes from a map. The format is described in docs/dataset_format.md.

#include <map>
#include <string>
#include <vector>

#include "drl/core/point_cloud.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/transform_buffer.hpp"
#include "drl/replay/tum_trajectory.hpp"
#include "drl/core/laser_scan.hpp"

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

/// Reads a dataset directory. Throws drl::Error naming the file and line on a missing,
/// truncated or malformed file.
Dataset readDataset(const std::string& directory);

/// Writes a dataset directory (created if needed) in the same format. Cloud frames whose file
/// is not already the one this directory needs (a dataset read elsewhere) are copied.
void writeDataset(const Dataset& dataset, const std::string& directory);

}  // namespace drl

#include "drl/replay/dataset_impl.hpp"
