#pragma once
// Writes an OccupancyGrid as a ROS map_server map (yaml + binary P5 pgm), the inverse of
// loadOccupancyGrid: pixels are map_saver's (occupied 0, free 254, unknown 205; negate 0,
// occupied_thresh 0.65, free_thresh 0.196), image row 0 is the top (the last grid row), and
// numbers are written in their shortest exact decimal form, so loading the files back gives
// the same cells, resolution and origin position bit for bit (the origin yaw goes through
// atan2 and back, exact to rounding). Intermediate cell values 1..99 (from
// "scale" maps) are written as the trinary class they fall in (occupied above 65, free below
// 20, unknown otherwise): only trinary grids round-trip exactly.

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/core/pose.hpp"

namespace drl {

/// Shortest decimal text that parses back to exactly `v` (std::to_chars round-trip form).
inline std::string exactNumber(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

/// map_saver pixel value of one cell.
inline unsigned char mapPixel(std::int8_t cell) {
  if (cell < 0) return 205;
  if (cell > 65) return 0;    // p = cell / 100 > occupied_thresh 0.65
  if (cell < 20) return 254;  // p < free_thresh 0.196
  return 205;
}

namespace detail {

/// Replaces `target` by the completely written `temporary` (rename within one directory is
/// atomic on POSIX): a reader never sees half a map, and a failed write leaves the old file.
inline void commitFile(const std::filesystem::path& temporary,
                       const std::filesystem::path& target) {
  std::error_code ec;
  std::filesystem::rename(temporary, target, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    throw Error("cannot write '" + target.string() + "': rename failed");
  }
}

}  // namespace detail

/// Writes `yaml_path` and, next to it, the image `<yaml stem>.pgm` (referenced by a relative
/// path so the pair can be moved together). Each file is written to a temporary next to it
/// and renamed into place, image first, so an interrupted or failed save never leaves a
/// truncated map behind. Throws drl::Error on a bad grid or a write failure, naming the file.
inline void writeOccupancyGrid(const OccupancyGrid& grid, const std::string& yaml_path) {
  if (grid.width <= 0 || grid.height <= 0 ||
      grid.cells.size() !=
          static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(grid.height)) {
    throw Error("writeOccupancyGrid: grid size does not match its cells");
  }
  if (!(grid.resolution > 0.0) || !std::isfinite(grid.resolution) || !isFinite(grid.origin)) {
    throw Error("writeOccupancyGrid: resolution must be positive and the origin finite");
  }
  const std::filesystem::path yaml(yaml_path);
  std::filesystem::path image = yaml;
  image.replace_extension(".pgm");
  if (yaml.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(yaml.parent_path(), ec);
    if (ec) throw Error("cannot create the directory of map file '" + yaml_path + "'");
  }

  const std::filesystem::path image_tmp = image.string() + ".tmp";
  std::ofstream pgm(image_tmp, std::ios::binary);
  if (!pgm) throw Error("cannot write map image '" + image.string() + "'");
  pgm << "P5\n# drl occupancy grid\n" << grid.width << ' ' << grid.height << "\n255\n";
  std::vector<char> row(static_cast<std::size_t>(grid.width));
  for (int r = 0; r < grid.height; ++r) {
    const int j = grid.height - 1 - r;  // image row 0 is the top of the map
    for (int i = 0; i < grid.width; ++i)
      row[static_cast<std::size_t>(i)] = static_cast<char>(mapPixel(grid.at(i, j)));
    pgm.write(row.data(), static_cast<std::streamsize>(row.size()));
  }
  pgm.close();
  if (!pgm) {
    std::error_code ec;
    std::filesystem::remove(image_tmp, ec);
    throw Error("error writing map image '" + image.string() + "'");
  }
  detail::commitFile(image_tmp, image);

  const std::filesystem::path yaml_tmp = yaml.string() + ".tmp";
  std::ofstream out(yaml_tmp);
  if (!out) throw Error("cannot write map file '" + yaml_path + "'");
  const Eigen::Vector2d& o = grid.origin.translation();
  out << "image: " << image.filename().string() << "\n"
      << "resolution: " << exactNumber(grid.resolution) << "\n"
      << "origin: [" << exactNumber(o.x()) << ", " << exactNumber(o.y()) << ", "
      << exactNumber(yawOf(grid.origin)) << "]\n"
      << "negate: 0\n"
      << "occupied_thresh: 0.65\n"
      << "free_thresh: 0.196\n";
  out.close();
  if (!out) {
    std::error_code ec;
    std::filesystem::remove(yaml_tmp, ec);
    throw Error("error writing map file '" + yaml_path + "'");
  }
  detail::commitFile(yaml_tmp, yaml);
}

}  // namespace drl
