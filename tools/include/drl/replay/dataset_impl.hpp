#pragma once
// Reader and writer of drl datasets (format version 1, see docs/dataset_format.md).
//
// Files are read whole and split into whitespace-separated tokens by hand, and numbers are
// parsed with std::from_chars: a dataset holds millions of numbers and iostream extraction is
// several times slower; from_chars is also locale-independent (a program that set a German
// LC_NUMERIC must still read "0.5"), accepts "nan" / "inf" / "-inf", and rounds correctly, so
// floats written with %.9g and doubles written with %.17g read back bit-identical.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/io/cloud_file.hpp"
#include "drl/replay/dataset.hpp"

namespace drl {

namespace dataset_detail {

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

inline bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

/// One text file of a dataset, read whole, handed out line by line with line numbers so every
/// error can name the file and the line.
class TextFile {
 public:
  explicit TextFile(std::filesystem::path path) : path_(std::move(path)) {
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw Error("dataset '" + path_.string() + "': cannot open file");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw Error("dataset '" + path_.string() + "': read error");
    text_ = std::move(ss).str();
  }

  const std::filesystem::path& path() const { return path_; }

  /// Next line without its end of line (and without a trailing '\r'); false at end of file.
  bool nextLine(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string::npos ? text_.size() : end;
    line = std::string_view(text_).substr(pos_, stop - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = stop + 1;
    ++line_no_;
    return true;
  }

  /// Next line that is neither blank nor a '#' comment.
  bool nextDataLine(std::string_view& line) {
    while (nextLine(line)) {
      const auto first = line.find_first_not_of(" \t");
      if (first != std::string_view::npos && line[first] != '#') return true;
    }
    return false;
  }

  std::size_t lineNo() const { return line_no_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw Error("dataset '" + path_.string() + "' line " + std::to_string(line_no_) + ": " + what);
  }

 private:
  std::filesystem::path path_;
  std::string text_;
  std::size_t pos_ = 0;
  std::size_t line_no_ = 0;
};

inline void tokenize(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isBlank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !isBlank(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
}

/// Parses a whole token as a number (float, double or unsigned integer); "nan", "inf" and
/// "-inf" are accepted for floating-point types.
template <typename T>
T parseNumber(const TextFile& file, std::string_view token, std::string_view field) {
  T value{};
  const char* begin = token.data();
  const char* end = token.data() + token.size();
  // from_chars rejects a leading '+', which other writers may produce.
  if (begin != end && *begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end) {
    file.fail("field '" + std::string(field) + "': cannot parse '" + std::string(token) +
              "' as a number");
  }
  return value;
}

inline std::string parseFrame(std::string_view token) {
  return token == kEmptyFrame ? std::string() : std::string(token);
}

inline Pose3 parsePose(const TextFile& file, const std::vector<std::string_view>& t,
                       std::size_t first) {
  double v[7];
  static constexpr std::string_view names[7] = {"x", "y", "z", "qx", "qy", "qz", "qw"};
  for (int k = 0; k < 7; ++k) {
    v[k] = parseNumber<double>(file, t[first + k], names[k]);
    if (!std::isfinite(v[k]))
      file.fail("non-finite pose value '" + std::string(t[first + k]) + "'");
  }
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (q.norm() < 1e-6) file.fail("zero quaternion");
  return makePose3(Eigen::Vector3d(v[0], v[1], v[2]), q);
}

inline double parseStamp(const TextFile& file, std::string_view token, std::string_view field) {
  const double s = parseNumber<double>(file, token, field);
  if (!std::isfinite(s))
    file.fail("non-finite " + std::string(field) + " '" + std::string(token) + "'");
  return s;
}

/// Checks the number of data lines of a file against its manifest entry.
inline void checkCount(const TextFile& file, std::size_t expected, std::size_t found,
                       const char* what) {
  if (expected != found) {
    throw Error("dataset '" + file.path().string() + "': expected " + std::to_string(expected) +
                " " + what + " (as the manifest says), found " + std::to_string(found));
  }
}

inline std::vector<LaserScan> readScans(const std::filesystem::path& path, std::size_t expected) {
  TextFile file(path);
  std::vector<LaserScan> scans;
  scans.reserve(expected);
  std::vector<std::string_view> t;
  std::string_view line;
  while (file.nextDataLine(line)) {
    tokenize(line, t);
    // stamp receive_time seq frame_id + 7 floats + N + ranges + M + intensities
    if (t.size() < 13) {
      file.fail("expected at least 13 fields (stamp ... N ranges M intensities), found " +
                std::to_string(t.size()));
    }
    LaserScan s;
    s.stamp = parseStamp(file, t[0], "stamp");
    s.receive_time = parseStamp(file, t[1], "receive_time");
    (void)parseNumber<std::uint64_t>(file, t[2], "seq");  // checked, not kept: LaserScan has no seq
    s.frame_id = parseFrame(t[3]);
    s.angle_min = parseNumber<float>(file, t[4], "angle_min");
    s.angle_max = parseNumber<float>(file, t[5], "angle_max");
    s.angle_increment = parseNumber<float>(file, t[6], "angle_increment");
    s.time_increment = parseNumber<float>(file, t[7], "time_increment");
    s.scan_time = parseNumber<float>(file, t[8], "scan_time");
    s.range_min = parseNumber<float>(file, t[9], "range_min");
    s.range_max = parseNumber<float>(file, t[10], "range_max");
    const auto n = parseNumber<std::size_t>(file, t[11], "N");
    if (n > t.size() || t.size() < 13 + n) {
      file.fail("N = " + std::to_string(n) + " ranges announced, but only " +
                std::to_string(t.size() - 12) +
                " values follow (the ranges and the intensity count M)");
    }
    s.ranges.resize(n);
    for (std::size_t i = 0; i < n; ++i) s.ranges[i] = parseNumber<float>(file, t[12 + i], "range");
    const auto m = parseNumber<std::size_t>(file, t[12 + n], "M");
    if (m > t.size() || t.size() != 13 + n + m) {
      file.fail("M = " + std::to_string(m) + " intensities announced, but " +
                std::to_string(t.size() - 13 - n) + " values follow");
    }
    if (m != 0 && m != n) {
      file.fail("M = " + std::to_string(m) + " intensities for N = " + std::to_string(n) +
                " ranges: there must be none or one per beam");
    }
    s.intensities.resize(m);
    for (std::size_t i = 0; i < m; ++i) {
      s.intensities[i] = parseNumber<float>(file, t[13 + n + i], "intensity");
    }
    if (!scans.empty() && s.stamp < scans.back().stamp) {
      file.fail("scan stamps must not decrease (scans are kept in stamp order)");
    }
    scans.push_back(std::move(s));
  }
  checkCount(file, expected, scans.size(), "scans");
  return scans;
}

inline void readTransforms(const std::filesystem::path& path, std::size_t expected,
                           std::vector<TransformSample>& out) {
  TextFile file(path);
  out.reserve(expected);
  std::vector<std::string_view> t;
  std::string_view line;
  while (file.nextDataLine(line)) {
    tokenize(line, t);
    if (t.size() != 11) {
      file.fail("expected 11 fields 'stamp parent child tx ty tz qx qy qz qw is_static', found " +
                std::to_string(t.size()));
    }
    TransformSample s;
    s.stamp = parseStamp(file, t[0], "stamp");
    s.parent = parseFrame(t[1]);
    s.child = parseFrame(t[2]);
    if (s.parent.empty() || s.child.empty()) file.fail("empty frame name");
    s.transform = parsePose(file, t, 3);
    if (t[10] != "0" && t[10] != "1") {
      file.fail("field 'is_static': expected 0 or 1, found '" + std::string(t[10]) + "'");
    }
    s.is_static = t[10] == "1";
    out.push_back(std::move(s));
  }
  checkCount(file, expected, out.size(), "transforms");
}

inline std::vector<OdometrySample> readOdometry(const std::filesystem::path& path,
                                                std::size_t expected) {
  TextFile file(path);
  std::vector<OdometrySample> out;
  out.reserve(expected);
  std::vector<std::string_view> t;
  std::string_view line;
  constexpr std::size_t kFields = 3 + 7 + 6 + 36 + 36;
  while (file.nextDataLine(line)) {
    tokenize(line, t);
    if (t.size() != kFields) {
      file.fail("expected " + std::to_string(kFields) +
                " fields (stamp frame_id child_frame_id, pose, twist, 2 x 36 covariances), "
                "found " +
                std::to_string(t.size()));
    }
    OdometrySample s;
    s.stamp = parseStamp(file, t[0], "stamp");
    s.frame_id = parseFrame(t[1]);
    s.child_frame_id = parseFrame(t[2]);
    s.pose = parsePose(file, t, 3);
    for (int k = 0; k < 6; ++k) s.twist(k) = parseNumber<double>(file, t[10 + k], "twist");
    // Row-major as in nav_msgs; Eigen matrices are column-major, hence (r, c) indexing.
    for (int k = 0; k < 36; ++k) {
      s.pose_covariance(k / 6, k % 6) = parseNumber<double>(file, t[16 + k], "pose_covariance");
      s.twist_covariance(k / 6, k % 6) = parseNumber<double>(file, t[52 + k], "twist_covariance");
    }
    out.push_back(std::move(s));
  }
  checkCount(file, expected, out.size(), "odometry messages");
  return out;
}

/// Reads a cloud stream's index.txt; checks every frame file exists with the size its line
/// announces, so a truncated frame is reported when the dataset is opened, not mid-replay.
inline std::vector<CloudFrame> readCloudIndex(const std::filesystem::path& stream_dir,
                                              std::size_t expected) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(stream_dir, ec)) {
    throw Error("dataset '" + stream_dir.string() + "': cloud stream directory missing");
  }
  TextFile file(stream_dir / kCloudIndexName);
  std::vector<CloudFrame> out;
  out.reserve(expected);
  std::vector<std::string_view> t;
  std::string_view line;
  while (file.nextDataLine(line)) {
    tokenize(line, t);
    if (t.size() != 6) {
      file.fail("expected 6 fields 'stamp frame_id file points normals intensities', found " +
                std::to_string(t.size()));
    }
    CloudFrame f;
    f.stamp = parseStamp(file, t[0], "stamp");
    f.frame_id = parseFrame(t[1]);
    const fs::path rel(t[2]);
    if (rel.is_absolute() || rel.filename() != rel) {
      file.fail("file '" + std::string(t[2]) +
                "' must be a plain file name inside the stream directory");
    }
    f.file = (stream_dir / rel).string();
    f.points = parseNumber<std::size_t>(file, t[3], "points");
    for (int k = 4; k < 6; ++k) {
      if (t[k] != "0" && t[k] != "1") {
        file.fail(std::string("field '") + (k == 4 ? "normals" : "intensities") +
                  "': expected 0 or 1, found '" + std::string(t[k]) + "'");
      }
    }
    f.has_normals = t[4] == "1";
    f.has_intensities = t[5] == "1";
    if (!out.empty() && f.stamp < out.back().stamp) {
      file.fail("cloud stamps must not decrease (frames are kept in stamp order)");
    }
    const auto size = fs::file_size(f.file, ec);
    if (ec) throw Error("dataset '" + f.file + "': cannot open file (" + ec.message() + ")");
    const auto want = cloudFileSize(f.points, f.has_normals, f.has_intensities);
    if (size != want) {
      throw Error("dataset '" + f.file + "': " + std::to_string(size) + " bytes, but " +
                  file.path().string() + " line " + std::to_string(file.lineNo()) + " (" +
                  std::to_string(f.points) + " points) needs " + std::to_string(want) +
                  (size < want ? " (truncated)" : ""));
    }
    out.push_back(std::move(f));
  }
  if (out.size() != expected) {
    throw Error("dataset '" + file.path().string() + "': expected " + std::to_string(expected) +
                " cloud frames (as the manifest says), found " + std::to_string(out.size()));
  }
  return out;
}

/// Directory of a cloud stream: clouds/<topic as a file name>.
inline std::string cloudStreamDir(const std::string& topic) {
  std::string name = TransformBuffer::normalize(topic);
  std::replace(name.begin(), name.end(), '/', '.');
  return "clouds/" + name;
}

/// File name of frame k: zero-padded so a directory listing is in frame order.
inline std::string cloudFrameFileName(std::size_t k) {
  std::string digits = std::to_string(k);
  if (digits.size() < 6) digits.insert(0, 6 - digits.size(), '0');
  return digits + ".bin";
}

/// A path from the manifest, relative to the dataset directory.
inline std::filesystem::path entryPath(const TextFile& manifest, const std::filesystem::path& dir,
                                       std::string_view relative) {
  const std::filesystem::path p(relative);
  if (p.is_absolute()) {
    manifest.fail("file '" + std::string(relative) + "' must be relative to the dataset directory");
  }
  return dir / p;
}

// ---------------------------------------------------------------------------------------------
// Writing. Numbers go through std::to_chars (locale-independent, same digits as printf "%.*g").

inline void appendNumber(std::string& out, double v, int precision) {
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

inline void appendFloat(std::string& out, float v) { appendNumber(out, v, 9); }
inline void appendDouble(std::string& out, double v) { appendNumber(out, v, 17); }

template <typename Int>
inline void appendInt(std::string& out, Int v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, r.ptr);
}

/// "secs.nsecs" with 9 decimals, as ROS stamps are written by the converter.
inline void appendStamp(std::string& out, double stamp, const std::string& what) {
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

/// Frame name as written: no leading '/', "-" when empty; whitespace cannot be stored.
inline std::string frameToken(const std::string& name, const std::string& what) {
  const std::string n = TransformBuffer::normalize(name);
  if (n.empty()) return std::string(kEmptyFrame);
  if (n.find_first_of(" \t\r\n") != std::string::npos) {
    throw Error("writeDataset: frame name '" + name + "' in " + what + " contains whitespace");
  }
  return n;
}

inline void appendPose(std::string& out, const Pose3& p) {
  const Eigen::Quaterniond q(p.linear());
  const Eigen::Vector3d& t = p.translation();
  for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) {
    out += ' ';
    appendDouble(out, v);
  }
}

inline void writeFile(const std::filesystem::path& path, const std::string& content) {
  std::FILE* f = std::fopen(path.string().c_str(), "wb");
  if (!f) throw Error("writeDataset: cannot create '" + path.string() + "'");
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  if (std::fclose(f) != 0 || !ok)
    throw Error("writeDataset: error writing '" + path.string() + "'");
}

/// File name of a topic: no leading '/', other '/' replaced by '.'.
inline std::string topicFileName(const std::string& topic) {
  std::string name = TransformBuffer::normalize(topic);
  std::replace(name.begin(), name.end(), '/', '.');
  return name + ".txt";
}

inline void checkTopic(const std::string& topic, const char* what) {
  if (TransformBuffer::normalize(topic).empty() ||
      topic.find_first_of(" \t\r\n") != std::string::npos) {
    throw Error(std::string("writeDataset: invalid ") + what + " topic name '" + topic + "'");
  }
}

}  // namespace dataset_detail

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

inline Dataset readDataset(const std::string& directory) {
  namespace fs = std::filesystem;
  namespace d = dataset_detail;
  const fs::path dir(directory);
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw Error("dataset directory '" + directory + "' does not exist");
  if (!fs::is_directory(dir, ec)) throw Error("dataset '" + directory + "' is not a directory");
  const fs::path manifest_path = dir / d::kManifestName;
  if (!fs::exists(manifest_path, ec)) {
    throw Error("dataset '" + manifest_path.string() +
                "': manifest missing (is this a drl dataset directory?)");
  }

  d::TextFile manifest(manifest_path);
  std::string_view line;
  if (!manifest.nextLine(line) || line != d::kFormatLine) {
    manifest.fail("first line must be '" + std::string(d::kFormatLine) + "', found '" +
                  std::string(line) + "'");
  }

  Dataset ds;
  struct Entry {
    std::string topic;
    fs::path file;
    std::size_t count;
  };
  std::vector<Entry> scan_entries, odometry_entries, cloud_entries;
  bool have_transforms = false, have_ground_truth = false, have_source = false;
  std::size_t transforms_count = 0, ground_truth_count = 0;
  fs::path transforms_file, ground_truth_file;
  std::set<std::string> topics;
  std::vector<std::string_view> t;

  const auto count = [&](std::string_view token) {
    return d::parseNumber<std::size_t>(manifest, token, "count");
  };
  const auto expectFields = [&](std::size_t n, const char* usage) {
    if (t.size() != n) {
      manifest.fail("expected '" + std::string(usage) + "', found " + std::to_string(t.size()) +
                    " fields");
    }
  };
  const auto once = [&](bool& seen, std::string_view key) {
    if (seen) manifest.fail("duplicate '" + std::string(key) + "' entry");
    seen = true;
  };
  const auto newTopic = [&](std::string_view topic) {
    if (!topics.insert(std::string(topic)).second) {
      manifest.fail("topic '" + std::string(topic) + "' listed twice");
    }
  };

  while (manifest.nextDataLine(line)) {
    d::tokenize(line, t);
    const std::string_view key = t[0];
    if (key == "source") {
      once(have_source, key);
      // Free text: everything after the key, trimmed.
      std::string_view rest = line.substr(line.find("source") + 6);
      const auto b = rest.find_first_not_of(" \t");
      rest = b == std::string_view::npos ? std::string_view() : rest.substr(b);
      while (!rest.empty() && d::isBlank(rest.back())) rest.remove_suffix(1);
      ds.source = std::string(rest);
    } else if (key == "scans") {
      expectFields(5, "scans <topic> <file> <count> <frame_id>");
      newTopic(t[1]);
      scan_entries.push_back({std::string(t[1]), d::entryPath(manifest, dir, t[2]), count(t[3])});
    } else if (key == "clouds") {
      expectFields(5, "clouds <topic> <directory> <count> <frame_id>");
      newTopic(t[1]);
      cloud_entries.push_back({std::string(t[1]), d::entryPath(manifest, dir, t[2]), count(t[3])});
    } else if (key == "odometry") {
      expectFields(4, "odometry <topic> <file> <count>");
      newTopic(t[1]);
      odometry_entries.push_back(
          {std::string(t[1]), d::entryPath(manifest, dir, t[2]), count(t[3])});
    } else if (key == "transforms") {
      expectFields(3, "transforms <file> <count>");
      once(have_transforms, key);
      transforms_file = d::entryPath(manifest, dir, t[1]);
      transforms_count = count(t[2]);
    } else if (key == "ground_truth") {
      expectFields(4, "ground_truth <file> <count> <frame_id>");
      once(have_ground_truth, key);
      ground_truth_file = d::entryPath(manifest, dir, t[1]);
      ground_truth_count = count(t[2]);
      ds.ground_truth_frame = d::parseFrame(t[3]);
    } else {
      manifest.fail("unknown key '" + std::string(key) +
                    "' (expected source, scans, clouds, odometry, transforms or ground_truth)");
    }
  }

  for (const auto& e : scan_entries) ds.scans[e.topic] = d::readScans(e.file, e.count);
  for (const auto& e : cloud_entries) ds.clouds[e.topic] = d::readCloudIndex(e.file, e.count);
  for (const auto& e : odometry_entries) ds.odometry[e.topic] = d::readOdometry(e.file, e.count);
  if (have_transforms) d::readTransforms(transforms_file, transforms_count, ds.transforms);
  if (have_ground_truth) {
    if (!fs::exists(ground_truth_file, ec)) {
      throw Error("dataset '" + ground_truth_file.string() + "': cannot open file");
    }
    ds.ground_truth = readTumTrajectory(ground_truth_file.string());
    if (ds.ground_truth.size() != ground_truth_count) {
      throw Error("dataset '" + ground_truth_file.string() + "': expected " +
                  std::to_string(ground_truth_count) +
                  " ground-truth poses (as the manifest says), found " +
                  std::to_string(ds.ground_truth.size()));
    }
  }
  return ds;
}

inline void writeDataset(const Dataset& dataset, const std::string& directory) {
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

  std::set<std::string> file_names;
  const auto uniqueFile = [&](const std::string& rel, const std::string& topic) {
    if (!file_names.insert(rel).second) {
      throw Error("writeDataset: topic '" + topic + "' maps to the file '" + rel +
                  "' of another topic");
    }
  };

  if (!dataset.scans.empty()) fs::create_directories(dir / "scans", ec);
  std::string out;
  for (const auto& [topic, scans] : dataset.scans) {
    d::checkTopic(topic, "scan");
    const std::string rel = "scans/" + d::topicFileName(topic);
    uniqueFile(rel, topic);
    out.assign(d::kScanHeader);
    for (std::size_t k = 0; k < scans.size(); ++k) {
      const LaserScan& s = scans[k];
      const std::string what = "scan " + std::to_string(k) + " of '" + topic + "'";
      if (k > 0 && s.stamp < scans[k - 1].stamp) {
        throw Error("writeDataset: " + what +
                    " is older than the previous one (scans must be in "
                    "stamp order)");
      }
      if (!s.intensities.empty() && s.intensities.size() != s.ranges.size()) {
        throw Error("writeDataset: " + what + " has " + std::to_string(s.intensities.size()) +
                    " intensities for " + std::to_string(s.ranges.size()) + " ranges");
      }
      d::appendStamp(out, s.stamp, what);
      out += ' ';
      d::appendStamp(out, s.receive_time, what);
      out += ' ';
      d::appendInt(out, k);  // seq: LaserScan keeps none, the index is the natural sequence
      out += ' ';
      out += d::frameToken(s.frame_id, what);
      for (float v : {s.angle_min, s.angle_max, s.angle_increment, s.time_increment, s.scan_time,
                      s.range_min, s.range_max}) {
        out += ' ';
        d::appendFloat(out, v);
      }
      out += ' ';
      d::appendInt(out, s.ranges.size());
      for (float r : s.ranges) {
        out += ' ';
        d::appendFloat(out, r);
      }
      out += ' ';
      d::appendInt(out, s.intensities.size());
      for (float v : s.intensities) {
        out += ' ';
        d::appendFloat(out, v);
      }
      out += '\n';
    }
    d::writeFile(dir / rel, out);
    const std::string frame =
        scans.empty() ? std::string(d::kEmptyFrame) : d::frameToken(scans.front().frame_id, topic);
    manifest +=
        "scans " + topic + " " + rel + " " + std::to_string(scans.size()) + " " + frame + "\n";
  }

  for (const auto& [topic, frames] : dataset.clouds) {
    d::checkTopic(topic, "cloud");
    const std::string rel = d::cloudStreamDir(topic);
    uniqueFile(rel, topic);
    const fs::path stream_dir = dir / rel;
    fs::create_directories(stream_dir, ec);
    if (!fs::is_directory(stream_dir, ec)) {
      throw Error("writeDataset: cannot create directory '" + stream_dir.string() + "'");
    }
    out.assign(d::kCloudIndexHeader);
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const CloudFrame& f = frames[k];
      const std::string what = "cloud frame " + std::to_string(k) + " of '" + topic + "'";
      if (k > 0 && f.stamp < frames[k - 1].stamp) {
        throw Error("writeDataset: " + what +
                    " is older than the previous one (clouds must be in stamp order)");
      }
      const std::string name = d::cloudFrameFileName(k);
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
      d::appendStamp(out, f.stamp, what);
      out += ' ' + d::frameToken(f.frame_id, what) + ' ' + name + ' ';
      d::appendInt(out, f.points);
      out += f.has_normals ? " 1" : " 0";
      out += f.has_intensities ? " 1\n" : " 0\n";
    }
    d::writeFile(stream_dir / d::kCloudIndexName, out);
    const std::string frame = frames.empty() ? std::string(d::kEmptyFrame)
                                             : d::frameToken(frames.front().frame_id, topic);
    manifest +=
        "clouds " + topic + " " + rel + " " + std::to_string(frames.size()) + " " + frame + "\n";
  }

  if (!dataset.odometry.empty()) fs::create_directories(dir / "odometry", ec);
  for (const auto& [topic, samples] : dataset.odometry) {
    d::checkTopic(topic, "odometry");
    const std::string rel = "odometry/" + d::topicFileName(topic);
    uniqueFile(rel, topic);
    out.assign(d::kOdometryHeader);
    for (const auto& s : samples) {
      const std::string what = "odometry of '" + topic + "'";
      d::appendStamp(out, s.stamp, what);
      out += ' ' + d::frameToken(s.frame_id, what) + ' ' + d::frameToken(s.child_frame_id, what);
      d::appendPose(out, s.pose);
      for (int k = 0; k < 6; ++k) {
        out += ' ';
        d::appendDouble(out, s.twist(k));
      }
      for (const auto* m : {&s.pose_covariance, &s.twist_covariance}) {
        for (int k = 0; k < 36; ++k) {
          out += ' ';
          d::appendDouble(out, (*m)(k / 6, k % 6));  // row-major, as nav_msgs
        }
      }
      out += '\n';
    }
    d::writeFile(dir / rel, out);
    manifest += "odometry " + topic + " " + rel + " " + std::to_string(samples.size()) + "\n";
  }

  out.assign(d::kTfHeader);
  for (const auto& s : dataset.transforms) {
    const std::string what = "transform '" + s.parent + "' <- '" + s.child + "'";
    if (TransformBuffer::normalize(s.parent).empty() ||
        TransformBuffer::normalize(s.child).empty()) {
      throw Error("writeDataset: empty frame name in " + what);
    }
    d::appendStamp(out, s.stamp, what);
    out += ' ' + d::frameToken(s.parent, what) + ' ' + d::frameToken(s.child, what);
    d::appendPose(out, s.transform);
    out += s.is_static ? " 1\n" : " 0\n";
  }
  d::writeFile(dir / "tf.txt", out);
  manifest += "transforms tf.txt " + std::to_string(dataset.transforms.size()) + "\n";

  if (!dataset.ground_truth.empty()) {
    out.assign(d::kTumHeader);
    for (const auto& p : dataset.ground_truth) {
      d::appendStamp(out, p.stamp, "ground truth");
      d::appendPose(out, p.pose);
      out += '\n';
    }
    d::writeFile(dir / "ground_truth.tum", out);
    manifest += "ground_truth ground_truth.tum " + std::to_string(dataset.ground_truth.size()) +
                " " + d::frameToken(dataset.ground_truth_frame, "ground truth") + "\n";
  }
  // Last, so a failed write never leaves a manifest pointing at missing or partial files.
  d::writeFile(dir / d::kManifestName, manifest);
}

}  // namespace drl
