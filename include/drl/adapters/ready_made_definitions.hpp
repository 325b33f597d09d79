#pragma once
// What stands behind drl/adapters/ready_made.hpp: the policy bundles of the ready-made
// localizers and the definitions of their members, explicitly instantiated. Include it in
// exactly one translation unit of a program (a second one defines the instantiations twice
// and fails to link).

#include <memory>
#include <string>
#include <utility>

#include "drl/adapters/ready_made.hpp"
#include "drl/adapters/yaml_occupancy_grid.hpp"
#include "drl/core/error.hpp"
#include "drl/global/branch_and_bound_2d.hpp"
#include "drl/pipeline/map_cache.hpp"
#include "drl/pipeline/planar_localizer.hpp"
#include "drl/pipeline/spatial_localizer.hpp"

namespace drl {
namespace detail {

template <ReadyMade Kind>
struct ReadyMadeType;
template <>
struct ReadyMadeType<ReadyMade::Planar> {
  using Type = PlanarLocalizer<>;
};
template <>
struct ReadyMadeType<ReadyMade::PlanarGlobal> {
  using Type = PlanarLocalizer<PointToLine, PointToPoint, BranchAndBound2D>;
};
template <>
struct ReadyMadeType<ReadyMade::Spatial> {
  using Type = SpatialLocalizer<>;
};

}  // namespace detail

template <ReadyMade Kind>
struct ReadyLocalizer<Kind>::Impl {
  typename detail::ReadyMadeType<Kind>::Type localizer;
};

template <ReadyMade Kind>
ReadyLocalizer<Kind>::ReadyLocalizer(const MapInput& map, const Config& config,
                                     MapCacheReport* cache_report) {
  using L = typename detail::ReadyMadeType<Kind>::Type;
  // The ready-made bundles have no MapUpdater slot: a map update the parameters ask for would
  // silently not happen.
  if (config.map_update.mode != MapUpdateMode::None) {
    throw Error(std::string("map_update.mode ") + mapUpdateModeName(config.map_update.mode) +
                ": the ready-made localizers do not update the map (use drl::PlanarLocalizer "
                "or drl::SpatialLocalizer with a MapUpdater, docs/map_update.md)");
  }
  if constexpr (kSpatial) {
    impl_ = std::make_unique<Impl>(Impl{makeSpatialLocalizer<L>(map, config, cache_report)});
  } else {
    impl_ = std::make_unique<Impl>(Impl{makePlanarLocalizer<L>(
        map, config, makePlanarGlobal<typename L::GlobalType>(config), cache_report)});
  }
}

template <ReadyMade Kind>
ReadyLocalizer<Kind>::ReadyLocalizer(ReadyLocalizer&&) noexcept = default;
template <ReadyMade Kind>
ReadyLocalizer<Kind>& ReadyLocalizer<Kind>::operator=(ReadyLocalizer&&) noexcept = default;
template <ReadyMade Kind>
ReadyLocalizer<Kind>::~ReadyLocalizer() = default;

template <ReadyMade Kind>
UpdateReport ReadyLocalizer<Kind>::update(const PointCloud& cloud, const Pose3& odometry,
                                          double stamp) {
  return impl_->localizer.update(cloud, odometry, stamp);
}

template <ReadyMade Kind>
void ReadyLocalizer<Kind>::setPose(const Pose3& pose, double stamp) {
  impl_->localizer.setPose(pose, stamp);
}

template <ReadyMade Kind>
void ReadyLocalizer<Kind>::clearPose() {
  impl_->localizer.clearPose();
}

template <ReadyMade Kind>
std::optional<Pose3> ReadyLocalizer<Kind>::pose() const {
  return impl_->localizer.pose();
}

template <ReadyMade Kind>
bool ReadyLocalizer<Kind>::lost() const {
  return impl_->localizer.lost();
}

template <ReadyMade Kind>
void ReadyLocalizer<Kind>::setSensorPose(const Pose3& sensor_in_base) {
  if constexpr (kSpatial) {
    impl_->localizer.preprocess.setSensorPose(sensor_in_base);
  } else {
    impl_->localizer.setSensorOrigin(sensor_in_base.translation());
  }
}

template <class L>
requires(!L::kSpatial) L
    loadReadyLocalizer(const std::string& map_yaml, const PlanarPipelineConfig& config,
                       MapCacheReport* cache_report) {
  PlanarPipelineConfig resolved = config;
  resolved.map.cache = mapCachePath(config.map.cache, map_yaml);
  return L(loadOccupancyGrid(map_yaml), resolved, cache_report);
}

template class ReadyLocalizer<ReadyMade::Planar>;
template class ReadyLocalizer<ReadyMade::PlanarGlobal>;
template class ReadyLocalizer<ReadyMade::Spatial>;
template ReadyPlanarLocalizer loadReadyLocalizer<ReadyPlanarLocalizer>(const std::string&,
                                                                       const PlanarPipelineConfig&,
                                                                       MapCacheReport*);
template ReadyPlanarGlobalLocalizer loadReadyLocalizer<ReadyPlanarGlobalLocalizer>(
    const std::string&, const PlanarPipelineConfig&, MapCacheReport*);

}  // namespace drl
