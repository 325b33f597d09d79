#pragma once
// The Jarvis recording of the shared datasets (datasets/jarvis): the "circular path fast" bag
// converted into a drl dataset, the i-108 occupancy grid it was recorded in, and how its ground
// truth maps into that grid's frame (datasets README: a static correction and 0.135 s latency).

#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <drl/core/occupancy_grid.hpp>
#include <drl/core/pose.hpp>
#include <drl/replay/dataset.hpp>
#include <optional>
#include <string>

#include "test_support.hpp"

namespace drl::test {

struct JarvisRecording {
  Dataset data;
  OccupancyGrid grid;
};

/// The bag, converted once per test process into test_scratch/<scratch_name>, and its map;
/// nothing (after a WARN saying why) when the shared datasets are absent or python3-rosbag
/// cannot convert the bag: the caller skips the rest of its test.
inline std::optional<JarvisRecording> loadJarvisCircularPathFast(const std::string& scratch_name) {
  const std::string bag = sharedPathOrWarn("datasets/jarvis/jarvis_circular_path_fast.bag");
  if (bag.empty()) return std::nullopt;
  const std::string map_file = sharedPathOrWarn("datasets/jarvis/i-108_10mm.yaml");
  if (map_file.empty()) return std::nullopt;
  const std::string dir = convertBag(bag, scratch_name);
  if (dir.empty()) {
    WARN("SKIPPED: python3-rosbag is not available to convert the bag");
    return std::nullopt;
  }
  return JarvisRecording{readDataset(dir), loadOccupancyGrid(map_file)};
}

/// Ground truth frame -> map frame (apply as correction.inverse() * truth).
inline Pose3 jarvisGroundTruthCorrection() {
  return toPose3(makePose2(-14.51151285146342, -3.732753388857713, 0.02680906954013));
}

}  // namespace drl::test
