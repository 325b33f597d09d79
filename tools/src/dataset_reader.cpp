// Reader of drl datasets (tools/include/drl/replay/dataset_reader.hpp).
#include "drl/replay/dataset_reader.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/io/cloud_file.hpp"
#include "drl/replay/dataset_format.hpp"
#include "drl/replay/dataset_text.hpp"
#include "drl/replay/dataset_types.hpp"
#include "drl/replay/tum_trajectory.hpp"

namespace drl {

namespace dataset_detail {
namespace {  // helpers of this file only

/// Every record of `file` as parse(tokens, records so far) makes it, their number checked
/// against the manifest's.
template <typename T, typename Parse>
std::vector<T> readRecords(TextFile& file, std::size_t expected, const char* what, Parse&& parse) {
  std::vector<T> out;
  out.reserve(expected);
  std::vector<std::string_view> t;
  while (file.nextRecord(t)) out.push_back(parse(t, out));
  checkCount(file.path(), expected, out.size(), what);
  return out;
}

std::vector<LaserScan> readScans(const std::filesystem::path& path, std::size_t expected) {
  TextFile file(path);
  const auto parse = [&](const std::vector<std::string_view>& t,
                         const std::vector<LaserScan>& scans) {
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
    return s;
  };
  return readRecords<LaserScan>(file, expected, "scans", parse);
}

std::vector<TransformSample> readTransforms(const std::filesystem::path& path,
                                            std::size_t expected) {
  TextFile file(path);
  const auto parse = [&](const std::vector<std::string_view>& t,
                         const std::vector<TransformSample>&) {
    expectFields(file, t, 11, "'stamp parent child tx ty tz qx qy qz qw is_static'");
    TransformSample s;
    s.stamp = parseStamp(file, t[0], "stamp");
    s.parent = parseFrame(t[1]);
    s.child = parseFrame(t[2]);
    if (s.parent.empty() || s.child.empty()) file.fail("empty frame name");
    s.transform = parsePose(file, t, 3);
    s.is_static = parseFlag(file, t[10], "is_static");
    return s;
  };
  return readRecords<TransformSample>(file, expected, "transforms", parse);
}

std::vector<OdometrySample> readOdometry(const std::filesystem::path& path, std::size_t expected) {
  TextFile file(path);
  const auto parse = [&](const std::vector<std::string_view>& t,
                         const std::vector<OdometrySample>&) {
    expectFields(file, t, 3 + 7 + 6 + 36 + 36,
                 "(stamp frame_id child_frame_id, pose, twist, 2 x 36 covariances)");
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
    return s;
  };
  return readRecords<OdometrySample>(file, expected, "odometry messages", parse);
}

/// Reads a cloud stream's index.txt; checks every frame file exists with the size its line
/// announces, so a truncated frame is reported when the dataset is opened, not mid-replay.
std::vector<CloudFrame> readCloudIndex(const std::filesystem::path& stream_dir,
                                       std::size_t expected) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(stream_dir, ec)) {
    throw Error("dataset '" + stream_dir.string() + "': cloud stream directory missing");
  }
  TextFile file(stream_dir / kCloudIndexName);
  const auto parse = [&](const std::vector<std::string_view>& t,
                         const std::vector<CloudFrame>& out) {
    expectFields(file, t, 6, "'stamp frame_id file points normals intensities'");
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
    f.has_normals = parseFlag(file, t[4], "normals");
    f.has_intensities = parseFlag(file, t[5], "intensities");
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
    return f;
  };
  return readRecords<CloudFrame>(file, expected, "cloud frames", parse);
}

/// A path from the manifest, relative to the dataset directory.
std::filesystem::path entryPath(const TextFile& manifest, const std::filesystem::path& dir,
                                std::string_view relative) {
  const std::filesystem::path p(relative);
  if (p.is_absolute()) {
    manifest.fail("file '" + std::string(relative) + "' must be relative to the dataset directory");
  }
  // Inside the dataset: a '..' component could reach any file of the machine.
  for (const auto& part : p)
    if (part == "..")
      manifest.fail("file '" + std::string(relative) +
                    "' must be inside the dataset directory (no '..')");
  return dir / p;
}

}  // namespace
}  // namespace dataset_detail

Dataset readDataset(const std::string& directory, const DatasetSelection& selection) {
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

  for (const std::string& wanted : selection.scan_topics) {
    const auto is = [&](const Entry& e) { return e.topic == wanted; };
    if (std::find_if(scan_entries.begin(), scan_entries.end(), is) != scan_entries.end()) continue;
    std::string have;
    for (const Entry& e : scan_entries) have += (have.empty() ? "" : ", ") + e.topic;
    throw Error("dataset '" + directory + "' has no scan topic '" + wanted + "' (it has " +
                (have.empty() ? std::string("none") : have) + ")");
  }
  for (const auto& e : scan_entries) {
    const auto& wanted = selection.scan_topics;
    if (wanted.empty() || std::find(wanted.begin(), wanted.end(), e.topic) != wanted.end())
      ds.scans[e.topic] = d::readScans(e.file, e.count);
  }
  for (const auto& e : cloud_entries) ds.clouds[e.topic] = d::readCloudIndex(e.file, e.count);
  for (const auto& e : odometry_entries) ds.odometry[e.topic] = d::readOdometry(e.file, e.count);
  if (have_transforms) ds.transforms = d::readTransforms(transforms_file, transforms_count);
  if (have_ground_truth) {
    if (!fs::exists(ground_truth_file, ec)) {
      throw Error("dataset '" + ground_truth_file.string() + "': cannot open file");
    }
    ds.ground_truth = readTumTrajectory(ground_truth_file.string());
    d::checkCount(ground_truth_file, ground_truth_count, ds.ground_truth.size(),
                  "ground-truth poses");
  }
  return ds;
}

}  // namespace drl
