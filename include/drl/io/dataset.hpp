#pragma once
// drl's on-disk dataset: what tools/rosbag_to_dataset writes from a ROS 1 bag and what the
// simulator writes from a map. The format is described in docs/dataset_format.md.

#include <map>
#include <string>
#include <vector>

#include "drl/core/pose.hpp"
#include "drl/core/transform_buffer.hpp"
#include "drl/io/tum_trajectory.hpp"
#include "drl/sensors/laser_scan.hpp"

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

struct Dataset {
  std::string source;                                      // bag path or "simulated ..."
  std::map<std::string, std::vector<LaserScan>> scans;     // topic -> scans in stamp order
  std::vector<TransformSample> transforms;                 // /tf and /tf_static, in file order
  std::map<std::string, std::vector<OdometrySample>> odometry;  // topic -> messages
  Trajectory ground_truth;                                 // empty when none was recorded
  std::string ground_truth_frame;                          // frame of the ground truth poses

  /// Fills a transform buffer with every transform of the dataset.
  void fillTransformBuffer(TransformBuffer& buffer) const;
};

/// Reads a dataset directory. Throws drl::Error naming the file and line on a missing,
/// truncated or malformed file.
Dataset readDataset(const std::string& directory);

/// Writes a dataset directory (created if needed) in the same format.
void writeDataset(const Dataset& dataset, const std::string& directory);

}  // namespace drl

#include "drl/io/dataset_impl.hpp"
