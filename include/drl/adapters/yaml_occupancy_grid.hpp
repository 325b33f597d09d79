#pragma once
// Loads a ROS map_server occupancy grid (map yaml + image) with yaml-cpp. The image path is
// resolved relative to the yaml's folder; the conversion follows map_server's rules
// (drl/io/map_image.hpp). Errors name the file, the key and, where yaml-cpp knows it, the line.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

#include "drl/adapters/yaml_duplicate_keys.hpp"
#include "drl/core/error.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/io/map_image.hpp"
#include "drl/io/pgm_image.hpp"

namespace drl {

namespace detail {

inline std::string yamlWhere(const std::string& path, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? "'" + path + "' line " + std::to_string(mark.line + 1) : "'" + path + "'";
}

template <class T>
T mapYamlValue(const YAML::Node& root, const std::string& path, const std::string& key) {
  const YAML::Node value = root[key];
  if (!value.IsDefined() || value.IsNull()) {
    throw Error("'" + path + "': missing required key '" + key + "'");
  }
  try {
    return value.as<T>();
  } catch (const YAML::Exception&) {
    throw Error(yamlWhere(path, value) + ": '" + key + "' has the wrong type, got '" +
                (value.IsScalar() ? value.Scalar() : std::string("<non-scalar>")) + "'");
  }
}

}  // namespace detail

/// Parses a map_server yaml; the image path is resolved relative to the yaml's folder.
inline MapDescription readMapDescription(const std::string& yaml_path) {
  if (!std::filesystem::exists(yaml_path))
    throw Error("map file '" + yaml_path + "' does not exist");
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::ParserException& e) {
    throw Error("'" + yaml_path + "' line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw Error("cannot read map file '" + yaml_path + "': " + e.what());
  }
  if (!root.IsMap()) throw Error("map file '" + yaml_path + "': expected 'key: value' lines");
  detail::requireUniqueKeys(root, yaml_path);
  MapDescription d;
  std::filesystem::path image = detail::mapYamlValue<std::string>(root, yaml_path, "image");
  if (image.is_relative()) image = std::filesystem::path(yaml_path).parent_path() / image;
  d.image = image.string();
  d.resolution = detail::mapYamlValue<double>(root, yaml_path, "resolution");
  const YAML::Node origin = root["origin"];
  if (!origin.IsDefined() || !origin.IsSequence() || origin.size() != 3) {
    throw Error("map file '" + yaml_path + "': origin must be [x, y, yaw]");
  }
  const auto xyz = detail::mapYamlValue<std::vector<double>>(root, yaml_path, "origin");
  d.origin_x = xyz[0];
  d.origin_y = xyz[1];
  d.origin_yaw = xyz[2];
  if (root["negate"].IsDefined())
    d.negate = detail::mapYamlValue<double>(root, yaml_path, "negate") != 0.0;
  d.occupied_thresh = detail::mapYamlValue<double>(root, yaml_path, "occupied_thresh");
  d.free_thresh = detail::mapYamlValue<double>(root, yaml_path, "free_thresh");
  if (root["mode"].IsDefined()) {
    const auto m = detail::mapYamlValue<std::string>(root, yaml_path, "mode");
    if (m == "trinary")
      d.mode = MapMode::Trinary;
    else if (m == "scale")
      d.mode = MapMode::Scale;
    else if (m == "raw")
      d.mode = MapMode::Raw;
    else
      throw Error("map file '" + yaml_path + "': unknown mode '" + m + "' (trinary, scale or raw)");
  }
  checkMapDescription(d, yaml_path);
  return d;
}

/// Loads a map_server occupancy grid; errors name the file and the problem.
inline OccupancyGrid loadOccupancyGrid(const std::string& yaml_path) {
  const MapDescription d = readMapDescription(yaml_path);
  if (!std::filesystem::exists(d.image)) {
    throw Error("map file '" + yaml_path + "': image '" + d.image + "' does not exist");
  }
  return makeOccupancyGrid(readPgm(d.image), d);
}

}  // namespace drl
