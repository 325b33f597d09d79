// Writer of drl datasets (tools/include/drl/replay/dataset_writer.hpp).
#include "drl/replay/dataset_writer.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/io/cloud_file.hpp"
#include "drl/replay/dataset_format.hpp"
#include "drl/replay/dataset_types.hpp"

namespace drl {

namespace dataset_detail {
namespace {  // helpers of this file only

void appendNumber(std::string& out, double v, int precision) {
  if (std::isnan(v)) {
    out += "nan";  // never "-nan": the format has one spelling
    return;
  }
  if (std::isinf(v)) {
    out += v > 0 ? "inf" : "-inf";
    return;
  }
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, precision);
  out.append(buf, r.ptr);
}

void appendFloat(std::string& out, float v) { appendNumber(out, v, 9); }
void appendDouble(std::string& out, double v) { appendNumber(out, v, 17); }

template <typename Int>
void appendInt(std::string& out, Int v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, r.ptr);
}

/// "secs.nsecs" with 9 decimals, as ROS stamps are written by the converter.
void appendStamp(std::string& out, double stamp, const std::string& what) {
  if (!std::isfinite(stamp)) throw Error("writeDataset: non-finite stamp in " + what);
  if (stamp < 0) out += '-';
  const double a = std::fabs(stamp);
  const double whole = std::floor(a);
  auto secs = static_cast<long long>(whole);
  auto nsecs = std::llround((a - whole) * 1e9);
  if (nsecs >= 1000000000LL) {
    ++secs;
    nsecs -= 1000000000LL;
  }
  appendInt(out, secs);
  out += '.';
  char buf[16];
  const auto r = std::to_chars(buf, buf + sizeof(buf), nsecs);
  out.append(9 - static_cast<std::size_t>(r.ptr - buf), '0');  // zero-pad to 9 digits
  out.append(buf, r.ptr);
}

void appendPose(std::string& out, const Pose3& p) {
  const Eigen::Quaterniond q(p.linear());
  const Eigen::Vector3d& t = p.translation();
  for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) {
    out += ' ';
    appendDouble(out, v);
  }
}

void writeFile(const std::filesystem::path& path, const std::string& content) {
  std::FILE* f = std::fopen(path.string().c_str(), "wb");
  if (!f) throw Error("writeDataset: cannot create '" + path.string() + "'");
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  if (std::fclose(f) != 0 || !ok)
    throw Error("writeDataset: error writing '" + path.string() + "'");
}

/// Relative file names already used by a dataset being written: two topics must not share one.
class FileNames {
 public:
  /// Checks a `kind` stream's topic and claims the path `relativePath(topic)` for it (a file or
  /// a directory, relative to the dataset); returns that path.
  template <class RelativePath>
  std::string claimStream(const std::string& topic, const char* kind, RelativePath relativePath) {
    checkTopic(topic, kind);
    std::string rel = relativePath(topic);
    if (!names_.insert(rel).second) {
      throw Error("writeDataset: topic '" + topic + "' maps to the file '" + rel +
                  "' of another topic");
    }
    return rel;
  }

 private:
  std::set<std::string> names_;
};

void checkStampOrder(double previous, double stamp, const std::string& what, const char* kind) {
  if (stamp < previous) {
    throw Error("writeDataset: " + what + " is older than the previous one (" + kind +
                " must be in stamp order)");
  }
}

/// The manifest line of a scan or cloud stream: kind, topic, path, record count and the frame
/// of its first record (the stream's frame).
template <class Records>
std::string streamLine(const char* kind, const std::string& topic, const std::string& rel,
                       const Records& records) {
  const std::string frame =
      records.empty() ? std::string(kEmptyFrame) : frameToken(records.front().frame_id, topic);
  return std::string(kind) + " " + topic + " " + rel + " " + std::to_string(records.size()) + " " +
         frame + "\n";
}

/// scans/<topic>.txt; returns the manifest line.
std::string writeScanStream(const std::filesystem::path& dir, const std::string& topic,
                            const std::vector<LaserScan>& scans, FileNames& names) {
  const std::string rel = names.claimStream(
      topic, "scan", [](const std::string& t) { return "scans/" + topicFileName(t); });
  std::string out(kScanHeader);
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const LaserScan& s = scans[k];
    const std::string what = "scan " + std::to_string(k) + " of '" + topic + "'";
    if (k > 0) checkStampOrder(scans[k - 1].stamp, s.stamp, what, "scans");
    if (!s.intensities.empty() && s.intensities.size() != s.ranges.size()) {
      throw Error("writeDataset: " + what + " has " + std::to_string(s.intensities.size()) +
                  " intensities for " + std::to_string(s.ranges.size()) + " ranges");
    }
    appendStamp(out, s.stamp, what);
    out += ' ';
    appendStamp(out, s.receive_time, what);
    out += ' ';
    appendInt(out, k);  // seq: LaserScan keeps none, the index is the natural sequence
    out += ' ';
    out += frameToken(s.frame_id, what);
    for (float v : {s.angle_min, s.angle_max, s.angle_increment, s.time_increment, s.scan_time,
                    s.range_min, s.range_max}) {
      out += ' ';
      appendFloat(out, v);
    }
    out += ' ';
    appendInt(out, s.ranges.size());
    for (float r : s.ranges) {
      out += ' ';
      appendFloat(out, r);
    }
    out += ' ';
    appendInt(out, s.intensities.size());
    for (float v : s.intensities) {
      out += ' ';
      appendFloat(out, v);
    }
    out += '\n';
  }
  writeFile(dir / rel, out);
  return streamLine("scans", topic, rel, scans);
}

/// clouds/<topic>/index.txt, with the frames copied there unless they already are; returns the
/// manifest line.
std::string writeCloudStream(const std::filesystem::path& dir, const std::string& topic,
                             const std::vector<CloudFrame>& frames, FileNames& names) {
  namespace fs = std::filesystem;
  const std::string rel = names.claimStream(topic, "cloud", cloudStreamDir);
  const fs::path stream_dir = dir / rel;
  std::error_code ec;
  fs::create_directories(stream_dir, ec);
  if (!fs::is_directory(stream_dir, ec)) {
    throw Error("writeDataset: cannot create directory '" + stream_dir.string() + "'");
  }
  std::string out(kCloudIndexHeader);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const CloudFrame& f = frames[k];
    const std::string what = "cloud frame " + std::to_string(k) + " of '" + topic + "'";
    if (k > 0) checkStampOrder(frames[k - 1].stamp, f.stamp, what, "clouds");
    const std::string name = cloudFrameFileName(k);
    const fs::path target = stream_dir / name;
    // appendCloud wrote the file in place already; a frame read from another dataset is
    // copied (its size checked first, so a truncated source is not propagated).
    if (!(fs::exists(target, ec) && fs::equivalent(f.file, target, ec))) {
      const auto size = fs::file_size(f.file, ec);
      if (ec || size != cloudFileSize(f.points, f.has_normals, f.has_intensities)) {
        throw Error("writeDataset: " + what + ": file '" + f.file +
                    "' is missing or does not hold " + std::to_string(f.points) + " points");
      }
      fs::copy_file(f.file, target, fs::copy_options::overwrite_existing, ec);
      if (ec) {
        throw Error("writeDataset: cannot copy '" + f.file + "' to '" + target.string() +
                    "': " + ec.message());
      }
    }
    appendStamp(out, f.stamp, what);
    out += ' ' + frameToken(f.frame_id, what) + ' ' + name + ' ';
    appendInt(out, f.points);
    out += f.has_normals ? " 1" : " 0";
    out += f.has_intensities ? " 1\n" : " 0\n";
  }
  writeFile(stream_dir / kCloudIndexName, out);
  return streamLine("clouds", topic, rel, frames);
}

/// odometry/<topic>.txt; returns the manifest line.
std::string writeOdometryStream(const std::filesystem::path& dir, const std::string& topic,
                                const std::vector<OdometrySample>& samples, FileNames& names) {
  const std::string rel = names.claimStream(
      topic, "odometry", [](const std::string& t) { return "odometry/" + topicFileName(t); });
  std::string out(kOdometryHeader);
  for (const auto& s : samples) {
    const std::string what = "odometry of '" + topic + "'";
    appendStamp(out, s.stamp, what);
    out += ' ' + frameToken(s.frame_id, what) + ' ' + frameToken(s.child_frame_id, what);
    appendPose(out, s.pose);
    for (int k = 0; k < 6; ++k) {
      out += ' ';
      appendDouble(out, s.twist(k));
    }
    for (const auto* m : {&s.pose_covariance, &s.twist_covariance}) {
      for (int k = 0; k < 36; ++k) {
        out += ' ';
        appendDouble(out, (*m)(k / 6, k % 6));  // row-major, as nav_msgs
      }
    }
    out += '\n';
  }
  writeFile(dir / rel, out);
  return "odometry " + topic + " " + rel + " " + std::to_string(samples.size()) + "\n";
}

/// tf.txt; returns the manifest line.
std::string writeTransforms(const std::filesystem::path& dir,
                            const std::vector<TransformSample>& transforms) {
  std::string out(kTfHeader);
  for (const auto& s : transforms) {
    const std::string what = "transform '" + s.parent + "' <- '" + s.child + "'";
    if (TransformBuffer::normalize(s.parent).empty() ||
        TransformBuffer::normalize(s.child).empty()) {
      throw Error("writeDataset: empty frame name in " + what);
    }
    appendStamp(out, s.stamp, what);
    out += ' ' + frameToken(s.parent, what) + ' ' + frameToken(s.child, what);
    appendPose(out, s.transform);
    out += s.is_static ? " 1\n" : " 0\n";
  }
  writeFile(dir / "tf.txt", out);
  return "transforms tf.txt " + std::to_string(transforms.size()) + "\n";
}

/// ground_truth.tum; returns the manifest line.
std::string writeGroundTruth(const std::filesystem::path& dir, const Trajectory& poses,
                             const std::string& frame) {
  std::string out(kTumHeader);
  for (const auto& p : poses) {
    appendStamp(out, p.stamp, "ground truth");
    appendPose(out, p.pose);
    out += '\n';
  }
  writeFile(dir / "ground_truth.tum", out);
  return "ground_truth ground_truth.tum " + std::to_string(poses.size()) + " " +
         frameToken(frame, "ground truth") + "\n";
}

}  // namespace
}  // namespace dataset_detail

void writeDataset(const Dataset& dataset, const std::string& directory) {
  namespace fs = std::filesystem;
  namespace d = dataset_detail;
  const fs::path dir(directory);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw Error("writeDataset: cannot create directory '" + directory + "': " + ec.message());
  }
  // A stale manifest would describe the old files while the new ones are being written.
  fs::remove(dir / d::kManifestName, ec);

  std::string manifest(d::kFormatLine);
  manifest += '\n';
  std::string source = dataset.source;
  std::replace_if(
      source.begin(), source.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  manifest += "source " + source + "\n";

  d::FileNames names;
  if (!dataset.scans.empty()) fs::create_directories(dir / "scans", ec);
  for (const auto& [topic, scans] : dataset.scans) {
    manifest += d::writeScanStream(dir, topic, scans, names);
  }
  for (const auto& [topic, frames] : dataset.clouds) {
    manifest += d::writeCloudStream(dir, topic, frames, names);
  }
  if (!dataset.odometry.empty()) fs::create_directories(dir / "odometry", ec);
  for (const auto& [topic, samples] : dataset.odometry) {
    manifest += d::writeOdometryStream(dir, topic, samples, names);
  }
  manifest += d::writeTransforms(dir, dataset.transforms);
  if (!dataset.ground_truth.empty()) {
    manifest += d::writeGroundTruth(dir, dataset.ground_truth, dataset.ground_truth_frame);
  }
  // Last, so a failed write never leaves a manifest pointing at missing or partial files.
  d::writeFile(dir / d::kManifestName, manifest);
}

}  // namespace drl
