#pragma once
// The 6 DoF map update chosen at run time (MapUpdateConfig::mode, the 6 DoF parameter file's
// map_update section, drl_localize_3d --map-update): no update, or DRL's point integration in
// one of its three modes (drl/mapping/point_integration.hpp) into the voxel-hash map, updated
// in place. The 6 DoF occupancy update (OctoMap's OcTree, drl's own log-odds voxel map) is not
// available yet; asking for it is an error, not a silent no-op.

#include <Eigen/Core>
#include <cstdint>

#include "drl/core/error.hpp"
#include "drl/mapping/map_update_config.hpp"
#include "drl/mapping/map_updater.hpp"
#include "drl/mapping/point_integration.hpp"

namespace drl {

class SpatialMapUpdater {
 public:
  /// No map update.
  SpatialMapUpdater() = default;
  /// Throws drl::Error naming the map_update key of an invalid value, and for mode occupancy.
  explicit SpatialMapUpdater(const MapUpdateConfig& config) : mode_(config.mode) {
    if (mode_ == MapUpdateMode::Occupancy)
      throw Error(
          "map_update: mode occupancy is not available in 6 DoF yet (use points-full, "
          "points-inliers or points-outliers)");
    config.validate();
    if (mode_ != MapUpdateMode::None) {
      points_ = PointIntegration<3>(config.pointIntegration());
    }
  }

  MapUpdateMode mode() const { return mode_; }
  /// False in mode none: the Localizer's update step then skips the updater entirely.
  bool active() const { return mode_ != MapUpdateMode::None; }
  /// Points the point integration added over all updates.
  std::uint64_t pointsAdded() const { return points_.pointsAdded(); }

  template <class Map>
  bool update(Map& map, const MapUpdate<Eigen::Vector3f>& u) {
    return mode_ != MapUpdateMode::None && points_.update(map, u);
  }

 private:
  MapUpdateMode mode_ = MapUpdateMode::None;
  PointIntegration<3> points_;
};

}  // namespace drl
