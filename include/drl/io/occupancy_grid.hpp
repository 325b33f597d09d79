#pragma once
// ROS map_server occupancy grids (yaml + pgm). Cells follow map_server's semantics exactly:
// p = (255 - value) / 255 (or value / 255 with negate), occupied when p > occupied_thresh,
// free when p < free_thresh, unknown otherwise (trinary), with "scale" and "raw" modes too.
// Image row 0 is the top, grid row 0 the bottom (map_server flips the image). A cell (i, j)
// has its centre at origin * ((i + 0.5) * resolution, (j + 0.5) * resolution), where origin is
// the pose (x, y, yaw) of the lower-left corner of the map.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/core/pose.hpp"
#include "drl/io/pgm_image.hpp"
#include "drl/io/simple_yaml.hpp"

namespace drl {

struct OccupancyGrid {
  static constexpr std::int8_t kFree = 0;
  static constexpr std::int8_t kOccupied = 100;
  static constexpr std::int8_t kUnknown = -1;

  double resolution = 0.05;        // metres per cell
  Pose2 origin = Pose2::Identity();  // lower-left corner of cell (0, 0) in the map frame
  int width = 0;
  int height = 0;
  std::vector<std::int8_t> cells;  // row-major, row 0 at the bottom; values -1, 0..100

  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < width && j < height; }
  std::int8_t at(int i, int j) const {
    return cells[static_cast<std::size_t>(j) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(i)];
  }
  std::int8_t& at(int i, int j) {
    return cells[static_cast<std::size_t>(j) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(i)];
  }
  Eigen::Vector2d cellCenter(int i, int j) const {
    return origin * Eigen::Vector2d((i + 0.5) * resolution, (j + 0.5) * resolution);
  }
  /// Cell containing a map-frame point; false when outside the grid.
  bool cellOf(const Eigen::Vector2d& p, int& i, int& j) const {
    const Eigen::Vector2d local = origin.inverse(Eigen::Isometry) * p;
    const double fi = std::floor(local.x() / resolution);
    const double fj = std::floor(local.y() / resolution);
    if (!(fi >= 0 && fj >= 0 && fi < width && fj < height)) return false;
    i = static_cast<int>(fi);
    j = static_cast<int>(fj);
    return true;
  }
  /// Occupancy at a map-frame point; unknown outside the grid.
  std::int8_t valueAt(const Eigen::Vector2d& p) const {
    int i, j;
    return cellOf(p, i, j) ? at(i, j) : kUnknown;
  }
  bool isFree(const Eigen::Vector2d& p) const { return valueAt(p) == kFree; }
  bool isOccupied(int i, int j, int threshold = kOccupied) const { return at(i, j) >= threshold; }
  std::size_t occupiedCount(int threshold = kOccupied) const {
    std::size_t n = 0;
    for (auto c : cells) n += c >= threshold ? 1u : 0u;
    return n;
  }
};

enum class MapMode { Trinary, Scale, Raw };

struct MapDescription {
  std::string image;  // resolved path of the image
  double resolution = 0.0;
  double origin_x = 0.0, origin_y = 0.0, origin_yaw = 0.0;
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  MapMode mode = MapMode::Trinary;
};

/// Parses a map_server yaml; the image path is resolved relative to the yaml's folder.
inline MapDescription readMapDescription(const std::string& yaml_path) {
  if (!std::filesystem::exists(yaml_path)) throw Error("map file '" + yaml_path + "' does not exist");
  const FlatYaml y = FlatYaml::load(yaml_path);
  MapDescription d;
  std::filesystem::path image = y.string("image");
  if (image.is_relative()) image = std::filesystem::path(yaml_path).parent_path() / image;
  d.image = image.string();
  d.resolution = y.number("resolution");
  const auto origin = y.numbers("origin");
  if (origin.size() != 3) throw Error("map file '" + yaml_path + "': origin must be [x, y, yaw]");
  d.origin_x = origin[0];
  d.origin_y = origin[1];
  d.origin_yaw = origin[2];
  d.negate = y.number("negate", 0.0) != 0.0;
  d.occupied_thresh = y.number("occupied_thresh");
  d.free_thresh = y.number("free_thresh");
  if (y.has("mode")) {
    const std::string m = y.string("mode");
    if (m == "trinary") d.mode = MapMode::Trinary;
    else if (m == "scale") d.mode = MapMode::Scale;
    else if (m == "raw") d.mode = MapMode::Raw;
    else throw Error("map file '" + yaml_path + "': unknown mode '" + m + "' (trinary, scale or raw)");
  }
  if (!(d.resolution > 0.0) || !std::isfinite(d.resolution)) {
    throw Error("map file '" + yaml_path + "': resolution must be a positive number");
  }
  if (!std::isfinite(d.origin_x) || !std::isfinite(d.origin_y) || !std::isfinite(d.origin_yaw)) {
    throw Error("map file '" + yaml_path + "': origin must be finite");
  }
  if (!(d.free_thresh >= 0.0 && d.free_thresh < d.occupied_thresh && d.occupied_thresh <= 1.0)) {
    throw Error("map file '" + yaml_path + "': need 0 <= free_thresh < occupied_thresh <= 1");
  }
  return d;
}

/// Converts an image to a grid with map_server's rules.
inline OccupancyGrid makeOccupancyGrid(const GrayImage& img, const MapDescription& d) {
  OccupancyGrid g;
  g.resolution = d.resolution;
  g.origin = makePose2(d.origin_x, d.origin_y, d.origin_yaw);
  g.width = img.width;
  g.height = img.height;
  g.cells.assign(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height),
                 OccupancyGrid::kUnknown);
  for (int row = 0; row < img.height; ++row) {
    for (int i = 0; i < img.width; ++i) {
      // map_server works on 8-bit values; rescale deeper images to 0..255.
      double color = img.max_value == 255 ? img.at(i, row) : 255.0 * img.at(i, row) / img.max_value;
      if (d.negate) color = 255.0 - color;
      std::int8_t v;
      if (d.mode == MapMode::Raw) {
        v = static_cast<std::int8_t>(std::lround(std::min(color, 127.0)));
      } else {
        const double occ = (255.0 - color) / 255.0;
        if (occ > d.occupied_thresh) {
          v = OccupancyGrid::kOccupied;
        } else if (occ < d.free_thresh) {
          v = OccupancyGrid::kFree;
        } else if (d.mode == MapMode::Trinary) {
          v = OccupancyGrid::kUnknown;
        } else {
          const double ratio = (occ - d.free_thresh) / (d.occupied_thresh - d.free_thresh);
          v = static_cast<std::int8_t>(1 + 98 * ratio);
        }
      }
      g.at(i, img.height - 1 - row) = v;
    }
  }
  return g;
}

/// Loads a map_server occupancy grid; errors name the file and the problem.
inline OccupancyGrid loadOccupancyGrid(const std::string& yaml_path) {
  const MapDescription d = readMapDescription(yaml_path);
  if (!std::filesystem::exists(d.image)) {
    throw Error("map file '" + yaml_path + "': image '" + d.image + "' does not exist");
  }
  return makeOccupancyGrid(readPgm(d.image), d);
}

/// Reference cloud: centres of the occupied cells (value >= threshold), z = 0.
inline PointCloud occupiedCellCenters(const OccupancyGrid& g, int threshold = OccupancyGrid::kOccupied) {
  PointCloud cloud;
  cloud.points.reserve(g.occupiedCount(threshold));
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      if (g.at(i, j) >= threshold) {
        const Eigen::Vector2d c = g.cellCenter(i, j);
        cloud.points.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()), 0.0f);
      }
    }
  }
  return cloud;
}

}  // namespace drl
