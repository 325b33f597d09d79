#pragma once
// The ready-made 6 DoF localizer (depth cameras, 3D lidars): a point map with normals (PCD /
// PLY, loaded by drl/adapters/pcl_io.hpp), the fused SpatialPreprocessor, ICP tracking and
// ICP recovery (objectives chosen at compile time) over one map search structure built once
// (default: the O(1) voxel hash, drl/search/voxel_hash.hpp). Mirrors PlanarLocalizer.

#include <algorithm>
#include <type_traits>
#include <utility>
#include <vector>

#include "drl/pipeline/spatial_pipeline_config.hpp"
#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/filters/normal_estimation.hpp"
#include "drl/filters/voxel_grid.hpp"
#include "drl/global/orientation_search.hpp"
#include "drl/pipeline/localizer.hpp"
#include "drl/pipeline/spatial_preprocessor.hpp"
#include "drl/registration/icp_3d.hpp"
#include "drl/search/spatial_map.hpp"
#include "drl/search/voxel_hash.hpp"

namespace drl {

/// Global = OrientationSearch re-acquires after a loss by searching orientations around the
/// last pose; NoStage keeps tracking from the last pose only.
template <class TrackingObjective = PointToPlane, class RecoveryObjective = PointToPlane,
          class Global = OrientationSearch, class Search = VoxelHash3>
using SpatialLocalizer = Localizer<SpatialMap<Search>, SpatialPreprocessor, Icp3<TrackingObjective>,
                                   Icp3<RecoveryObjective>, Global>;

/// The map ready for registration, built once: optional voxel downsampling, PCA normals when
/// the cloud has none (point-to-plane needs them), non-finite points dropped, then the search
/// structure for the largest distance any stage or validator will query.
template <class Search = VoxelHash3>
SpatialMap<Search> makeSpatialMap(const PointCloud& cloud, const SpatialPipelineConfig& c) {
  const LocalizerConfig& l = c.localizer;
  const float reach =
      std::max({c.tracking.icp.max_correspondence_distance,
                c.recovery.icp.max_correspondence_distance, l.tracking_validation.inlier_distance,
                l.recovery_validation.inlier_distance, l.global_validation.inlier_distance});
  SpatialMap<Search> m;
  const bool normals = cloud.hasNormals();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    if (normals) {
      const Eigen::Vector3f n = cloud.normals[i];
      if (!n.allFinite() || !(n.norm() > 1e-6f)) continue;
      m.normals.push_back(n.normalized());
    }
    m.points.push_back(cloud.points[i]);
  }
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
  return loc;
}

template <class L>
L makeSpatialLocalizer(const PointCloud& map_cloud, const SpatialPipelineConfig& c) {
  return makeSpatialLocalizer<L>(makeSpatialMap<typename L::MapType::SearchType>(map_cloud, c), c);
}

}  // namespace drl
