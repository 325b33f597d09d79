#pragma once
// The MapUpdater policy: integrates an accepted update into the map (none; all points; only
// the inliers, to densify what is there; only the outliers, to add what changed; a
// probabilistic voxel map with free-space removal along each ray, as OctoMap's
// insertPointCloud does). What the update step gives it, in MapUpdate:
//  - the registered cloud in the map frame (the preprocessed source moved by the accepted
//    pose; in the map's local frame when the Localizer has a map origin, see localizer.hpp),
//  - the accepted pose of the robot base and the sensor origin in the map frame (rays for
//    free-space clearing start there),
//  - the validator's inlier / outlier split, one flag per point (empty when the validator
//    does not provide one: an updater that needs it then does nothing),
//  - the stamp of the update.
// update() returns true when the map changed; the Localizer then re-prepares the stages that
// precompute per-map data (and the search structure must have been updated in place, e.g.
// drl/search/voxel_hash.hpp). The views are valid during the call only. An updater whose mode
// is chosen at run time may also have `bool active() const`: when it returns false the update
// step neither calls it nor copies the cloud (drl/mapping/planar_map_updater.hpp).
//
//   struct CountUpdates {  // a map updater that only counts
//     int updates = 0;
//     template <class Map>
//     bool update(Map&, const MapUpdate<typename Map::Vec>&) { ++updates; return false; }
//   };

#include <Eigen/Core>
#include <concepts>
#include <cstdint>
#include <span>

#include "drl/core/pose.hpp"

namespace drl {

template <class Vec>
struct MapUpdate {
  std::span<const Vec> cloud;             // registered points, map frame
  std::span<const std::uint8_t> inliers;  // per point of `cloud`: 1 inlier, 0 outlier; or empty
  Pose3 pose = Pose3::Identity();         // accepted robot base pose in the map
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();  // map frame
  double stamp = 0.0;
};

template <class U, class Map>
concept MapUpdater = requires(U& u, Map& map, const MapUpdate<typename Map::Vec>& update) {
  { u.update(map, update) } -> std::convertible_to<bool>;
};

/// No map update: the map stays as loaded (the Localizer removes the slot at compile time).
struct NoMapUpdate {
  template <class Map, class Update>
  bool update(Map&, const Update&) {
    return false;
  }
};

}  // namespace drl
