#pragma once
// map_server's rules for turning a map image into an occupancy grid: p = (255 - value) / 255 (or
// value / 255 with negate), occupied when p > occupied_thresh, free when p < free_thresh,
// unknown otherwise (trinary), with "scale" and "raw" modes too. Image row 0 is the top, grid
// row 0 the bottom (map_server flips the image). The yaml that describes a map is read in
// drl/adapters/yaml_occupancy_grid.hpp (yaml-cpp); this header needs no parser library.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "drl/core/error.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/core/pose.hpp"
#include "drl/io/pgm_image.hpp"

namespace drl {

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

/// Checks the values of a description; errors name the map file and the key.
inline void checkMapDescription(const MapDescription& d, const std::string& yaml_path) {
  if (!(d.resolution > 0.0) || !std::isfinite(d.resolution)) {
    throw Error("map file '" + yaml_path + "': resolution must be a positive number");
  }
  if (!std::isfinite(d.origin_x) || !std::isfinite(d.origin_y) || !std::isfinite(d.origin_yaw)) {
    throw Error("map file '" + yaml_path + "': origin must be finite");
  }
  if (!(d.free_thresh >= 0.0 && d.free_thresh < d.occupied_thresh && d.occupied_thresh <= 1.0)) {
    throw Error("map file '" + yaml_path + "': need 0 <= free_thresh < occupied_thresh <= 1");
  }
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

}  // namespace drl
