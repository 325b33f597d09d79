#pragma once
// Saves a drl::PointCloud as a binary PCD or PLY file through PCL's writers (the inverse of
// loadPointCloudFile in pcl_io.hpp), e.g. a map after point integration (drl_localize_3d
// --save-map). Normals are written when the cloud has one per point. The file is written to a
// temporary next to it and renamed into place, so a failed save never leaves a truncated map.

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>
#include <system_error>

#include "drl/adapters/pcl_console_quiet.hpp"
#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"

namespace drl {

/// Writes `cloud` to `path` (.pcd or .ply, binary). Throws drl::Error naming the file when the
/// extension is unknown, the cloud is empty or the write fails.
inline void savePointCloudFile(const PointCloud& cloud, const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext != ".pcd" && ext != ".ply")
    throw Error("cannot save point cloud '" + path + "': extension must be .pcd or .ply");
  if (cloud.empty()) throw Error("cannot save point cloud '" + path + "': the cloud is empty");
  const std::filesystem::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) {
    std::filesystem::create_directories(target.parent_path(), ec);
    if (ec) throw Error("cannot create the directory of point cloud file '" + path + "'");
  }
  // PCL picks the format from the name it is given, so the temporary keeps the extension.
  const std::filesystem::path temporary =
      target.parent_path() / (".~" + target.filename().string());
  detail::PclConsoleQuiet quiet;
  int rc = -1;
  auto write = [&](const auto& pcl_cloud) {
    rc = ext == ".pcd" ? pcl::io::savePCDFileBinary(temporary.string(), pcl_cloud)
                       : pcl::io::savePLYFileBinary(temporary.string(), pcl_cloud);
  };
  try {
    if (cloud.hasNormals()) {
      pcl::PointCloud<pcl::PointNormal> out;
      out.resize(cloud.size());
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        out[i].getVector3fMap() = cloud.points[i];
        out[i].getNormalVector3fMap() = cloud.normals[i];
      }
      write(out);
    } else {
      pcl::PointCloud<pcl::PointXYZ> out;
      out.resize(cloud.size());
      for (std::size_t i = 0; i < cloud.size(); ++i) out[i].getVector3fMap() = cloud.points[i];
      write(out);
    }
  } catch (const std::exception&) {
    rc = -1;  // PCL throws on some I/O errors and returns < 0 on others
  }
  if (rc < 0) {
    std::filesystem::remove(temporary, ec);
    throw Error("cannot write point cloud file '" + path + "'");
  }
  std::filesystem::rename(temporary, target, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    throw Error("cannot write point cloud file '" + path + "': rename failed");
  }
}

}  // namespace drl
