#pragma once
// The 3 DoF map update chosen at run time (MapUpdateConfig::mode, the parameter files'
// map_update section, drl_localize --map-update): no update, DRL's point integration in one of
// its three modes (drl/mapping/point_integration.hpp), or the log-odds occupancy grid with
// free-space clearing (drl/mapping/occupancy_grid_updater.hpp). One Localizer type then serves
// every mode, so a program that lets its user choose compiles the pipeline once; the choice
// costs one switch per accepted update. A program that fixes the mode at compile time uses
// the updater it needs directly as its MapUpdater policy.

#include <Eigen/Core>
#include <optional>
#include <span>
#include <utility>

#include "drl/core/error.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/mapping/map_update_config.hpp"
#include "drl/mapping/map_updater.hpp"
#include "drl/mapping/occupancy_grid_updater.hpp"
#include "drl/mapping/point_integration.hpp"

namespace drl {

class PlanarMapUpdater {
 public:
  /// No map update.
  PlanarMapUpdater() = default;
  /// `grid`: the map_server map the planar map was made from, with the normal radius
  /// makePlanarMap used (PlanarMapConfig::normal_radius). Throws drl::Error naming the
  /// map_update key of an invalid value.
  PlanarMapUpdater(const OccupancyGrid& grid, const MapUpdateConfig& config, double normal_radius)
      : mode_(config.mode) {
    config.validate();
    if (mode_ == MapUpdateMode::Occupancy) {
      occupancy_.emplace(grid, config.occupancy, normal_radius);
    } else if (mode_ != MapUpdateMode::None) {
      points_ = PointIntegration<2>(config.pointIntegration());
      base_grid_ = grid;  // what a saved map starts from (see currentGrid)
    }
  }

  MapUpdateMode mode() const { return mode_; }
  /// False in mode none: the Localizer's update step then skips the updater entirely.
  bool active() const { return mode_ != MapUpdateMode::None; }
  /// The occupancy updater (its log-odds grid and counters) in occupancy mode, else null.
  const OccupancyGridUpdater* occupancy() const { return occupancy_ ? &*occupancy_ : nullptr; }
  /// The next update's beams with no return (OccupancyGridUpdater::setNoReturnBeams); only
  /// the occupancy mode uses them.
  void setNoReturnBeams(std::span<const Eigen::Vector3f> ends_in_base) {
    if (occupancy_) occupancy_->setNoReturnBeams(ends_in_base);
  }
  /// Points the point integration added over all updates (0 in the other modes).
  std::uint64_t pointsAdded() const { return points_.pointsAdded(); }

  template <class Map>
  bool update(Map& map, const MapUpdate<Eigen::Vector2f>& u) {
    switch (mode_) {
      case MapUpdateMode::None:
        return false;
      case MapUpdateMode::Occupancy:
        return occupancy_->update(map, u);
      case MapUpdateMode::PointsFull:
      case MapUpdateMode::PointsInliers:
      case MapUpdateMode::PointsOutliers:
        return points_.update(map, u);
    }
    return false;
  }

  /// The map as a map_server grid, to save it: the occupancy grid in occupancy mode; in the
  /// point modes the loaded grid with every cell that holds a map point occupied (points are
  /// only ever added there). Throws drl::Error without a map update.
  template <class Map>
  OccupancyGrid currentGrid(const Map& map) const {
    if (occupancy_) return occupancy_->grid();
    if (mode_ == MapUpdateMode::None)
      throw Error("map_update: no map update configured, the map is the loaded one");
    OccupancyGrid g = base_grid_;
    for (const Eigen::Vector2f& p : map.points) {
      int i, j;
      if (g.cellOf(p.cast<double>(), i, j)) g.at(i, j) = OccupancyGrid::kOccupied;
    }
    return g;
  }

 private:
  MapUpdateMode mode_ = MapUpdateMode::None;
  std::optional<OccupancyGridUpdater> occupancy_;
  PointIntegration<2> points_;
  OccupancyGrid base_grid_;
};

}  // namespace drl
