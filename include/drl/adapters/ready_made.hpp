#pragma once
// The ready-made localizers behind a compile firewall. This header declares them and nothing
// of what is behind them (registrations, map preparation, global search), so a file that
// builds one and feeds it clouds compiles only its own code. Exactly one translation unit of
// the program compiles them:
//
//   // ready_made_localizers.cpp, compiled once
//   #include <drl/adapters/ready_made_definitions.hpp>
//
// A program that includes this header and has no such file fails to link, naming the member.
// The library stays header-only: the compiling unit is the user's (or the test suite's) own
// file, not a compiled drl library; it links drl::io (yaml-cpp, for map files). For another
// policy bundle, or access to the stages, use drl::PlanarLocalizer / drl::SpatialLocalizer
// (drl/pipeline/planar_localizer.hpp, spatial_localizer.hpp) directly.

#include <memory>
#include <optional>
#include <string>
#include <type_traits>

#include "drl/core/occupancy_grid.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/core/pose.hpp"
#include "drl/pipeline/planar_pipeline_config.hpp"
#include "drl/pipeline/spatial_pipeline_config.hpp"
#include "drl/pipeline/update_report.hpp"

namespace drl {

struct MapCacheReport;

/// Which ready-made localizer (the policies are in drl/adapters/ready_made_definitions.hpp).
enum class ReadyMade {
  Planar,        ///< 3 DoF tracking and recovery (ICP point-to-line, then point-to-point)
  PlanarGlobal,  ///< the same with branch-and-bound global localization (paper section 2.3)
  Spatial,       ///< 6 DoF tracking and recovery (ICP point-to-plane) on a voxel hash
};

/// A ready-made localizer: built from a map and a parameter set, fed clouds with odometry.
/// Poses are those of the robot's base in the map frame (planar: z = 0).
template <ReadyMade Kind>
class ReadyLocalizer {
 public:
  static constexpr bool kSpatial = Kind == ReadyMade::Spatial;
  using Config = std::conditional_t<kSpatial, SpatialPipelineConfig, PlanarPipelineConfig>;
  /// An occupancy grid (3 DoF) or a map cloud (6 DoF; normals used when it has them).
  using MapInput = std::conditional_t<kSpatial, PointCloud, OccupancyGrid>;

  /// Prepares the map (throws drl::Error on a map or parameter the localizer cannot use, and
  /// on a map_update.mode other than none: these localizers do not update the map);
  /// `cache_report`, when given, says whether the map preparation came from the map cache.
  explicit ReadyLocalizer(const MapInput& map, const Config& config = Config{},
                          MapCacheReport* cache_report = nullptr);
  /// Movable, not copyable; a moved-from localizer may only be assigned to or destroyed.
  ReadyLocalizer(ReadyLocalizer&&) noexcept;
  ReadyLocalizer& operator=(ReadyLocalizer&&) noexcept;
  ~ReadyLocalizer();

  /// One update (paper section 2): `cloud` in the base frame (planar: scan points with z = 0)
  /// or the sensor frame (spatial, see setSensorPose), `odometry` the base in the odometry
  /// frame at `stamp` (seconds).
  UpdateReport update(const PointCloud& cloud, const Pose3& odometry, double stamp);
  /// Starts tracking from a known pose (the initial pose). Without one,
  /// ReadyPlanarGlobalLocalizer searches the whole map (branch and bound) and
  /// ReadyPlanarLocalizer reports Status::NotInitialized.
  void setPose(const Pose3& pose, double stamp);
  void clearPose();
  std::optional<Pose3> pose() const;
  /// True once the escalation rules declared the robot lost (paper section 2.5).
  bool lost() const;
  /// Where the sensor sits on the base; identity until set. 6 DoF: the pose of the cloud's
  /// frame (clouds are transformed by it). 3 DoF: only its position is used, where the beams of
  /// the free-space check and of the map update start (scans come in the base frame).
  void setSensorPose(const Pose3& sensor_in_base);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

using ReadyPlanarLocalizer = ReadyLocalizer<ReadyMade::Planar>;
using ReadyPlanarGlobalLocalizer = ReadyLocalizer<ReadyMade::PlanarGlobal>;
using ReadySpatialLocalizer = ReadyLocalizer<ReadyMade::Spatial>;

/// A ready-made 3 DoF localizer (ReadyPlanarLocalizer or ReadyPlanarGlobalLocalizer) from a
/// map_server map file (MAP.yaml and its image, drl::loadOccupancyGrid); map.cache is resolved
/// against it as the programs do (mapCachePath: "" = next to the map, "none" = no cache).
/// Throws drl::Error naming the file on a missing or malformed map.
template <class L>
requires(!L::kSpatial) L
    loadReadyLocalizer(const std::string& map_yaml, const PlanarPipelineConfig& config = {},
                       MapCacheReport* cache_report = nullptr);

}  // namespace drl
