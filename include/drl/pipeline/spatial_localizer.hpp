#pragma once
// The ready-made 6 DoF localizer (depth cameras, 3D lidars): a point map with normals (PCD /
// PLY, loaded by drl/adapters/pcl_io.hpp), the fused SpatialPreprocessor, ICP tracking and
// ICP recovery (objectives chosen at compile time) over one map search structure built once
// (default: the O(1) voxel hash, drl/search/voxel_hash.hpp). Mirrors PlanarLocalizer.

#include <Eigen/Geometry>
#include <algorithm>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "drl/core/cloud_check.hpp"
#include "drl/core/cloud_traits.hpp"
#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/filters/normal_estimation.hpp"
#include "drl/filters/voxel_grid.hpp"
#include "drl/global/orientation_search.hpp"
#include "drl/mapping/point_integration.hpp"
#include "drl/mapping/spatial_map_updater.hpp"
#include "drl/pipeline/localizer.hpp"
#include "drl/pipeline/map_cache.hpp"
#include "drl/pipeline/policies.hpp"
#include "drl/pipeline/spatial_pipeline_config.hpp"
#include "drl/pipeline/spatial_preprocessor.hpp"
#include "drl/registration/icp_3d.hpp"
#include "drl/search/spatial_map.hpp"
#include "drl/search/voxel_hash.hpp"

namespace drl {

/// Global = OrientationSearch re-acquires after a loss by searching orientations around the
/// last pose; NoStage keeps tracking from the last pose only.
/// The policy bundle of the ready-made 6 DoF localizer (drl/pipeline/policies.hpp); derive
/// from it to change one slot, e.g. struct P : SpatialPolicies<> { using Observer = O; }.
template <class TrackingObjective = PointToPlane, class RecoveryObjective = PointToPlane,
          class GlobalStage = OrientationSearch, class Search = VoxelHash3>
using SpatialPolicies =
    StagePolicies<SpatialMap<Search>, SpatialPreprocessor, Icp3<TrackingObjective>,
                  Icp3<RecoveryObjective>, GlobalStage>;

template <class TrackingObjective = PointToPlane, class RecoveryObjective = PointToPlane,
          class GlobalStage = OrientationSearch, class Search = VoxelHash3>
using SpatialLocalizer =
    Localizer<SpatialPolicies<TrackingObjective, RecoveryObjective, GlobalStage, Search>>;

/// The origin makeSpatialMap uses for a cloud: zero for float clouds (their coordinates are
/// already local), the centre of the bounding box rounded to whole metres for double ones
/// (maps in UTM or other large coordinates, see the Localizer's map origin).
template <Cloud C>
Eigen::Vector3d spatialMapOrigin(const C& cloud) {
  if constexpr (std::is_same_v<cloud_scalar_t<C>, float>) {
    (void)cloud;
    return Eigen::Vector3d::Zero();
  } else {
    Eigen::AlignedBox3d box;
    for (std::size_t i = 0; i < cloudSize(cloud); ++i) {
      const Eigen::Vector3d p = cloudPosition(cloud, i).template cast<double>();
      if (p.allFinite()) box.extend(p);
    }
    return box.isEmpty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(box.center().array().round());
  }
}

/// makeSpatialMap's preparation of the points and normals taken from the cloud: downsampling,
/// normals, the search structure.
template <class Search>
SpatialMap<Search> prepareSpatialMap(SpatialMap<Search> m, const SpatialPipelineConfig& c,
                                     float reach) {
  if (c.map.voxel_size > 0.0f) {  // centroids lose the file's normals: re-estimate them
    std::vector<Eigen::Vector3f> down;
    VoxelGrid<3>(c.map.voxel_size).filter(m.points, down);
    m.points = std::move(down);
    m.normals.clear();
  }
  if (m.points.empty()) throw Error("spatial map: the map has no valid point");
  if (!m.hasNormals()) {
    if (c.map.normal_neighbours < 3) throw Error("spatial map: normal_neighbours must be >= 3");
    NormalEstimation estimation(c.map.normal_neighbours);
    std::vector<Eigen::Vector3f> kept;
    estimation.filter(m.points, kept);
    m.points = std::move(kept);
    m.normals = estimation.normals();
    if (m.points.empty()) throw Error("spatial map: no map point got a normal");
  }
  Search search;
  if constexpr (std::is_same_v<Search, VoxelHash3>) {
    if (!(c.map.search_resolution > 0.0f))
      throw Error("spatial map: search_resolution must be positive");
    search.resolution = c.map.search_resolution;
  }
  m.search = std::move(search);
  m.build(reach);
  return m;
}

/// The map ready for registration, built once: points relative to `origin` (subtracted in
/// the cloud's precision, then stored in float), optional voxel downsampling, PCA normals when
/// the cloud has none (point-to-plane needs them), non-finite points dropped, then the search
/// structure for the largest distance any stage or validator will query. Any drl cloud type
/// (drl/core/cloud_traits.hpp); give the Localizer the same origin (setMapOrigin).
///
/// With c.map.cache a path (and the voxel hash as search), the prepared map is loaded from that
/// cache file when it holds the map for these points, normals, origin and parameters, and
/// written to it otherwise (drl/pipeline/map_cache.hpp); what happened goes to `cache_report`.
template <class Search = VoxelHash3, class C>
SpatialMap<Search> makeSpatialMap(const C& cloud, const SpatialPipelineConfig& c,
                                  const Eigen::Vector3d& origin = Eigen::Vector3d::Zero(),
                                  MapCacheReport* cache_report = nullptr) {
  static_assert(checkCloud<C>());
  const LocalizerConfig& l = c.localizer;
  const float reach =
      std::max({c.tracking.icp.max_correspondence_distance,
                c.recovery.icp.max_correspondence_distance, l.tracking_validation.inlier_distance,
                l.recovery_validation.inlier_distance, l.global_validation.inlier_distance});
  SpatialMap<Search> m;
  const bool normals = cloudHasNormals(cloud);
  const bool shifted = !origin.isZero(0.0);
  using S = cloud_scalar_t<C>;
  const Eigen::Matrix<S, 3, 1> o = origin.cast<S>();
  for (std::size_t i = 0; i < cloudSize(cloud); ++i) {
    const Eigen::Vector3f p =
        shifted ? Eigen::Vector3f((cloudPosition(cloud, i) - o).template cast<float>())
                : cloudPoint(cloud, i);
    if (!p.allFinite()) continue;
    if constexpr (CloudWithNormals<C>) {
      if (normals) {
        const Eigen::Vector3f n = CloudTraits<C>::normal(cloud, i);
        if (!n.allFinite() || !(n.norm() > 1e-6f)) continue;
        m.normals.push_back(n.normalized());
      }
    }
    m.points.push_back(p);
  }
  (void)normals;
  const auto prepare = [&] { return prepareSpatialMap<Search>(std::move(m), c, reach); };
  if constexpr (std::is_same_v<Search, VoxelHash3>) {
    const std::string path = mapCacheFile(c.map.cache);
    return cachedMap<SpatialMap<Search>>(
        path, map_cache_detail::kSpatialVoxelHashKind,
        path.empty() ? 0 : spatialMapCacheKey(m.points, m.normals, origin, c.map, reach), prepare,
        cache_report);
  } else {
    if (cache_report) *cache_report = MapCacheReport{};
    return prepare();
  }
}

template <class L>
L makeSpatialLocalizer(SpatialMap<typename L::MapType::SearchType> map,
                       const SpatialPipelineConfig& c) {
  L loc(std::move(map), SpatialPreprocessor(c.preprocessing),
        typename L::TrackingType(c.tracking.icp), typename L::RecoveryType(c.recovery.icp),
        c.localizer);
  if constexpr (std::is_same_v<std::remove_cvref_t<decltype(loc.global)>, OrientationSearch>) {
    c.reacquisition.validate();
    loc.global.config = c.reacquisition;
  }
  // The map updaters drl's core knows are built from c.map_update; others stay as
  // default-constructed and can be assigned to loc.map_updater.
  if constexpr (std::is_same_v<typename L::MapUpdaterType, SpatialMapUpdater>) {
    loc.map_updater = SpatialMapUpdater(c.map_update);
  } else if constexpr (std::is_same_v<typename L::MapUpdaterType, PointIntegration<3>>) {
    loc.map_updater = PointIntegration<3>(c.map_update.pointIntegration());
  }
  return loc;
}

/// From a map cloud of any drl cloud type; double-precision clouds (UTM maps) get a map origin
/// (spatialMapOrigin), poses stay in the cloud's frame.
template <class L, Cloud C>
L makeSpatialLocalizer(const C& map_cloud, const SpatialPipelineConfig& c,
                       MapCacheReport* cache_report = nullptr) {
  const Eigen::Vector3d origin = spatialMapOrigin(map_cloud);
  L loc = makeSpatialLocalizer<L>(
      makeSpatialMap<typename L::MapType::SearchType>(map_cloud, c, origin, cache_report), c);
  loc.setMapOrigin(origin);
  return loc;
}

}  // namespace drl
