#pragma once
// Point cloud map files (PCD, PLY) through PCL IO, into drl::PointCloud with normals when the
// file has normal_x/normal_y/normal_z fields. Errors name the file and the problem; PCL's own
// console messages are silenced while loading so users see one clear message.

#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "drl/adapters/pcl_cloud.hpp"
#include "drl/adapters/pcl_console_quiet.hpp"
#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"

namespace drl {

namespace detail {
inline bool hasField(const pcl::PCLPointCloud2& c, const std::string& name) {
  return std::any_of(c.fields.begin(), c.fields.end(),
                     [&](const pcl::PCLPointField& f) { return f.name == name; });
}

// PCL's PCD reader crashes on some malformed files (seen with a non-PCD text file), so the
// header and the data size are checked here before PCL sees the file.
inline void validatePcdFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open point cloud file '" + path + "'");
  std::map<std::string, std::vector<std::string>> header;
  std::string line;
  std::string data_kind;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    static const std::set<std::string> known{"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                             "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (!known.count(key)) {
      throw Error("point cloud file '" + path +
                  "' is not a valid PCD file (unexpected header line '" + line.substr(0, 40) +
                  "')");
    }
    std::vector<std::string> values;
    for (std::string v; ss >> v;) values.push_back(v);
    header[key] = values;
    if (key == "DATA") {
      data_kind = values.empty() ? "" : values[0];
      break;
    }
  }
  for (const char* required : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS", "DATA"}) {
    if (!header.count(required)) {
      throw Error("point cloud file '" + path + "' is not a valid PCD file (header has no " +
                  required + " line)");
    }
  }
  const std::size_t fields = header["FIELDS"].size();
  if (fields == 0 || header["SIZE"].size() != fields || header["TYPE"].size() != fields ||
      (header.count("COUNT") && header["COUNT"].size() != fields)) {
    throw Error("point cloud file '" + path + "': FIELDS, SIZE, TYPE and COUNT disagree");
  }
  auto toCount = [&](const std::string& s, const char* what) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || s[0] == '-') {
      throw Error("point cloud file '" + path + "': bad " + what + " '" + s + "'");
    }
    return static_cast<std::size_t>(v);
  };
  if (header["POINTS"].size() != 1) throw Error("point cloud file '" + path + "': bad POINTS line");
  const std::size_t points = toCount(header["POINTS"][0], "POINTS");
  std::size_t point_bytes = 0;
  for (std::size_t f = 0; f < fields; ++f) {
    const std::size_t count = header.count("COUNT") ? toCount(header["COUNT"][f], "COUNT") : 1;
    point_bytes += toCount(header["SIZE"][f], "SIZE") * count;
  }
  if (data_kind == "binary") {
    const auto data_start = static_cast<std::size_t>(in.tellg());
    const auto file_size = static_cast<std::size_t>(std::filesystem::file_size(path));
    if (file_size < data_start || file_size - data_start < points * point_bytes) {
      throw Error("point cloud file '" + path + "' is truncated (binary data shorter than " +
                  std::to_string(points) + " points)");
    }
  } else if (data_kind == "ascii") {
    std::size_t rows = 0;
    while (std::getline(in, line)) rows += line.find_first_not_of(" \t\r") != std::string::npos;
    if (rows < points) {
      throw Error("point cloud file '" + path + "' is truncated (" + std::to_string(rows) + " of " +
                  std::to_string(points) + " points)");
    }
  } else if (data_kind != "binary_compressed") {
    throw Error("point cloud file '" + path + "': unknown DATA kind '" + data_kind + "'");
  }
}

inline void validatePlyFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) {
    throw Error("point cloud file '" + path + "' is not a PLY file (no 'ply' magic)");
  }
  while (std::getline(in, line)) {
    if (line.rfind("end_header", 0) == 0) return;
  }
  throw Error("point cloud file '" + path + "' is not a valid PLY file (no end_header)");
}

}  // namespace detail

/// Loads a .pcd or .ply file. Points with non-finite coordinates are dropped; normals are kept
/// when every kept point has finite normals in the file.
inline PointCloud loadPointCloudFile(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error("point cloud file '" + path + "' does not exist");
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  detail::PclConsoleQuiet quiet;  // for the whole load, conversions included
  {
    try {
      if (ext == ".pcd") {
        detail::validatePcdFile(path);
        rc = pcl::io::loadPCDFile(path, blob);
      } else if (ext == ".ply") {
        detail::validatePlyFile(path);
        rc = pcl::io::loadPLYFile(path, blob);
      } else {
        throw Error("point cloud file '" + path + "': unsupported extension '" + ext +
                    "' (expected .pcd or .ply)");
      }
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw Error("point cloud file '" + path + "' could not be parsed: " + e.what());
    }
  }
  if (rc < 0)
    throw Error("point cloud file '" + path + "' could not be parsed (malformed or truncated)");
  if (!detail::hasField(blob, "x") || !detail::hasField(blob, "y") ||
      !detail::hasField(blob, "z")) {
    throw Error("point cloud file '" + path + "' has no x/y/z fields");
  }
  const std::size_t expected = static_cast<std::size_t>(blob.width) * blob.height;
  if (blob.data.size() < expected * blob.point_step) {
    throw Error("point cloud file '" + path + "' is truncated");
  }
  PointCloud out;
  const bool with_normals = detail::hasField(blob, "normal_x") &&
                            detail::hasField(blob, "normal_y") &&
                            detail::hasField(blob, "normal_z");
  if (with_normals) {
    pcl::PointCloud<pcl::PointNormal> cloud;
    pcl::fromPCLPointCloud2(blob, cloud);
    out.reserve(cloud.size());
    bool normals_ok = true;
    for (const auto& p : cloud) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      const Eigen::Vector3f n(p.normal_x, p.normal_y, p.normal_z);
      normals_ok = normals_ok && n.allFinite() && n.norm() > 1e-6f;
      out.points.emplace_back(p.x, p.y, p.z);
      out.normals.push_back(n.allFinite() && n.norm() > 1e-6f ? n.normalized()
                                                              : Eigen::Vector3f::Zero());
    }
    if (!normals_ok) out.normals.clear();
  } else {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    pcl::fromPCLPointCloud2(blob, cloud);
    out.reserve(cloud.size());
    for (const auto& p : cloud) {
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
        out.points.emplace_back(p.x, p.y, p.z);
    }
  }
  if (out.empty()) throw Error("point cloud file '" + path + "' contains no valid point");
  return out;
}

}  // namespace drl
