// Uses core types, a PCL cloud through the adapter, the transform buffer, a map_server map
// through drl::io and OctoMap's OcTree through drl::octomap, from the installed headers; exits
// non-zero if anything computes wrongly.
#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>
#include <drl/adapters/octomap_occupancy.hpp>
#include <drl/adapters/pcl_cloud.hpp>
#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <drl/core/pose.hpp>
#include <drl/core/transform_buffer.hpp>
#include <filesystem>
#include <fstream>

int main() {
  pcl::PointCloud<pcl::PointNormal> cloud;
  pcl::PointNormal p;
  p.x = 1.0f;
  p.y = 2.0f;
  p.z = 3.0f;
  p.normal_x = 0.0f;
  p.normal_y = 0.0f;
  p.normal_z = 1.0f;
  cloud.push_back(p);
  if (drl::cloudSize(cloud) != 1 || !drl::cloudHasNormals(cloud)) return 1;

  drl::TransformBuffer tf;
  tf.add("odom", "base", 0.0, drl::toPose3(drl::makePose2(0, 0, 0)));
  tf.add("odom", "base", 1.0, drl::toPose3(drl::makePose2(2, 0, 0)));
  const drl::Pose3 mid = tf.lookup("odom", "base", 0.5);
  if (std::abs(mid.translation().x() - 1.0) > 1e-12) return 2;
  // A 2 x 1 map_server map (one occupied, one free cell) through drl::io's yaml-cpp loader.
  const auto dir = std::filesystem::temp_directory_path() / "drl_consumer_map";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "map.pgm", std::ios::binary) << "P5\n2 1\n255\n" << char(0) << char(254);
  std::ofstream(dir / "map.yaml") << "image: map.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\n"
                                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  const drl::OccupancyGrid grid = drl::loadOccupancyGrid((dir / "map.yaml").string());
  if (grid.width != 2 || grid.height != 1 || grid.at(0, 0) != drl::OccupancyGrid::kOccupied ||
      grid.at(1, 0) != drl::OccupancyGrid::kFree)
    return 3;
  // One voxel scored as a hit in an OcTree store, from unknown: 0.6, 0.69, then 0.77, over
  // the 0.7 occupancy threshold.
  drl::OctoMapOccupancyVoxels voxels{drl::OccupancyModel{}};
  const drl::VoxelKey key(3, -2, 1);
  const float hit = static_cast<float>(drl::OccupancyModel::logit(0.6));
  if (voxels.add(key, hit) != drl::VoxelState::Free) return 4;  // 0.6 < 0.7
  if (voxels.add(key, hit) != drl::VoxelState::Free) return 5;  // 0.69 < 0.7
  if (voxels.add(key, hit) != drl::VoxelState::Occupied) return 6;
  if (voxels.state(drl::VoxelKey(0, 0, 0)) != drl::VoxelState::Unknown) return 7;
  std::printf("drl consumer: ok\n");
  return 0;
}
