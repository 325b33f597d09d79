#pragma once
// Names and spellings of the drl dataset format (version 1, docs/dataset_format.md) shared by
// its reader and its writer: file names, column headers, how topics become file names and how
// frame names are stored.

#include <algorithm>
#include <string>
#include <string_view>

#include "drl/core/error.hpp"
#include "drl/core/transform_buffer.hpp"

namespace drl::dataset_detail {

inline constexpr std::string_view kFormatLine = "drl-dataset 1";
inline constexpr std::string_view kManifestName = "dataset.txt";
// An empty frame id would shift every later column of a line, so it is stored as "-".
inline constexpr std::string_view kEmptyFrame = "-";

inline constexpr const char* kScanHeader =
    "# stamp receive_time seq frame_id angle_min angle_max angle_increment time_increment "
    "scan_time range_min range_max N r_0 ... r_{N-1} M i_0 ... i_{M-1}\n";
inline constexpr const char* kTfHeader = "# stamp parent child tx ty tz qx qy qz qw is_static\n";
inline constexpr const char* kOdometryHeader =
    "# stamp frame_id child_frame_id x y z qx qy qz qw vx vy vz wx wy wz pose_covariance[36] "
    "twist_covariance[36] (row-major)\n";
inline constexpr const char* kTumHeader = "# t x y z qx qy qz qw\n";
inline constexpr const char* kCloudIndexHeader =
    "# stamp frame_id file points normals intensities  (frames of one cloud stream, see "
    "docs/dataset_format.md)\n";
inline constexpr std::string_view kCloudIndexName = "index.txt";

/// A topic with its leading '/' dropped and the other '/' replaced by '.'.
inline std::string topicStem(const std::string& topic) {
  std::string name = TransformBuffer::normalize(topic);
  std::replace(name.begin(), name.end(), '/', '.');
  return name;
}

/// File name of a scan or odometry topic.
inline std::string topicFileName(const std::string& topic) { return topicStem(topic) + ".txt"; }

/// Directory of a cloud stream: clouds/<topic as a file name>.
inline std::string cloudStreamDir(const std::string& topic) { return "clouds/" + topicStem(topic); }

/// File name of frame k: zero-padded so a directory listing is in frame order.
inline std::string cloudFrameFileName(std::size_t k) {
  std::string digits = std::to_string(k);
  if (digits.size() < 6) digits.insert(0, 6 - digits.size(), '0');
  return digits + ".bin";
}

inline void checkTopic(const std::string& topic, const char* what) {
  if (TransformBuffer::normalize(topic).empty() ||
      topic.find_first_of(" \t\r\n") != std::string::npos) {
    throw Error(std::string("writeDataset: invalid ") + what + " topic name '" + topic + "'");
  }
}

/// Frame name as written: no leading '/', "-" when empty; whitespace cannot be stored.
inline std::string frameToken(const std::string& name, const std::string& what) {
  const std::string n = TransformBuffer::normalize(name);
  if (n.empty()) return std::string(kEmptyFrame);
  if (n.find_first_of(" \t\r\n") != std::string::npos) {
    throw Error("writeDataset: frame name '" + name + "' in " + what + " contains whitespace");
  }
  return n;
}

/// Frame name as read: "-" is the empty name.
inline std::string parseFrame(std::string_view token) {
  return token == kEmptyFrame ? std::string() : std::string(token);
}

}  // namespace drl::dataset_detail
