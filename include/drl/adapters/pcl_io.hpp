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
#include <filesystem>
#include <string>
#include <vector>

#include "drl/adapters/pcl_cloud.hpp"
#include "drl/adapters/pcl_console_quiet.hpp"
#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/io/point_cloud_file_check.hpp"

namespace drl {

namespace detail {
inline bool hasField(const pcl::PCLPointCloud2& c, const std::string& name) {
  return std::any_of(c.fields.begin(), c.fields.end(),
                     [&](const pcl::PCLPointField& f) { return f.name == name; });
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
        checkPcdFile(path);
        rc = pcl::io::loadPCDFile(path, blob);
      } else if (ext == ".ply") {
        checkPlyFile(path);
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
  // PCL's conversion takes the address of the first point even when there is none (undefined
  // behaviour; a PLY of "element vertex 0" with stray data lines, found by scripts/fuzz.sh).
  if (expected == 0) return PointCloud{};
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
