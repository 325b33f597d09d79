#pragma once
// The 6 DoF map update chosen at run time (MapUpdateConfig::mode, the 6 DoF parameter file's
// map_update section, drl_localize_3d --map-update): no update, DRL's point integration in one
// of its three modes (drl/mapping/point_integration.hpp), or occupancy with free-space
// clearing in drl's hashed log-odds voxels (drl/mapping/occupancy_voxel_updater.hpp), all
// into the voxel-hash map, updated in place. OctoMap's OcTree as the occupancy store is the
// drl::octomap component's (drl/adapters/octomap_occupancy.hpp): this type stays free of it.

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "drl/mapping/map_update_config.hpp"
#include "drl/mapping/map_updater.hpp"
#include "drl/mapping/occupancy_voxel_updater.hpp"
#include "drl/mapping/occupancy_voxels.hpp"
#include "drl/mapping/point_integration.hpp"

namespace drl {

class SpatialMapUpdater {
 public:
  using OccupancyUpdater = OccupancyVoxelUpdater<HashedOccupancyVoxels>;

  /// No map update.
  SpatialMapUpdater() = default;
  /// Throws drl::Error naming the map_update key of an invalid value.
  explicit SpatialMapUpdater(const MapUpdateConfig& config) : mode_(config.mode) {
    config.validate();
    if (mode_ == MapUpdateMode::Occupancy) {
      occupancy_.emplace(HashedOccupancyVoxels(config.occupancy), config.occupancy,
                         config.points.normal_radius);
    } else if (mode_ != MapUpdateMode::None) {
      points_ = PointIntegration<3>(config.pointIntegration());
    }
  }

  MapUpdateMode mode() const { return mode_; }
  /// False in mode none: the Localizer's update step then skips the updater entirely.
  bool active() const { return mode_ != MapUpdateMode::None; }
  /// Points added to the map over all updates.
  std::uint64_t pointsAdded() const {
    return occupancy_ ? occupancy_->pointsAdded() : points_.pointsAdded();
  }
  /// Points removed from the map over all updates (occupancy only: point integration adds).
  std::uint64_t pointsRemoved() const { return occupancy_ ? occupancy_->pointsRemoved() : 0; }
  /// The occupancy voxels in mode occupancy (e.g. to save them as an OctoMap), else null.
  const OccupancyUpdater* occupancy() const { return occupancy_ ? &*occupancy_ : nullptr; }

  template <class Map>
  bool update(Map& map, const MapUpdate<Eigen::Vector3f>& u) {
    if (mode_ == MapUpdateMode::None) return false;
    return occupancy_ ? occupancy_->update(map, u) : points_.update(map, u);
  }

 private:
  MapUpdateMode mode_ = MapUpdateMode::None;
  PointIntegration<3> points_;
  std::optional<OccupancyUpdater> occupancy_;
};

}  // namespace drl
